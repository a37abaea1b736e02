#include <bbfem/linalg/solver_choice.hpp>

#include <bbfem/util/error.hpp>

namespace bbfem {

namespace {

/// make_switching_solver's solver (see the header).
class SwitchingSolver final : public LinearSolver {
 public:
  SwitchingSolver(const IterativeSolveOptions& iterative, int max_iterations)
      : iterative_(iterative), max_iterations_(max_iterations), pcg_(make_pcg_solver(iterative)) {}

  void analyze(const CscMatrix& A, const MatrixProperties& properties) override {
    properties_ = properties;
    if (direct_) direct_->analyze(A, properties);
    else pcg_->analyze(A, properties);
  }
  void factor(const CscMatrix& A) override {
    if (direct_) return direct_->factor(A);
    A_ = A;  // for the switch, which may come in a later solve
    pcg_->factor(A);
  }
  void solve(Eigen::VectorXd& b) override {
    if (direct_) return direct_->solve(b);
    pcg_->solve(b);
    if (pcg_->stats().last_iterations > max_iterations_) switch_to_direct();
  }
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance) override {
    if (direct_) return direct_->solve(b, x, tolerance);
    pcg_->solve(b, x, tolerance);
    if (pcg_->stats().last_iterations > max_iterations_) switch_to_direct();
  }
  bool is_iterative() const override { return !direct_; }
  std::unique_ptr<LinearSolver> another() const override { return make_pcg_solver(iterative_); }
  const LinearSolverStats& stats() const override {
    stats_ = pcg_->stats();
    if (direct_) {
      const LinearSolverStats& d = direct_->stats();
      const std::string preconditioner = stats_.preconditioner;
      const long iterations = stats_.iterations;
      const int analyses = stats_.analyses + d.analyses, factorizations = stats_.factorizations + d.factorizations,
                solves = stats_.solves + d.solves;
      const double seconds[] = {stats_.seconds_analysis + d.seconds_analysis,
                                stats_.seconds_factorization + d.seconds_factorization,
                                stats_.seconds_solve + d.seconds_solve};
      stats_ = d;
      stats_.preconditioner = preconditioner;
      stats_.iterations = iterations;
      stats_.analyses = analyses;
      stats_.factorizations = factorizations;
      stats_.solves = solves;
      stats_.seconds_analysis = seconds[0];
      stats_.seconds_factorization = seconds[1];
      stats_.seconds_solve = seconds[2];
    }
    return stats_;
  }
  std::string name() const override {
    return direct_ ? direct_->name() + " after " + pcg_->name() : pcg_->name();
  }

 private:
  void switch_to_direct() {
    direct_ = make_cholmod_solver();
    direct_->analyze(A_, properties_);
    direct_->factor(A_);
    A_ = CscMatrix();
  }

  IterativeSolveOptions iterative_;
  int max_iterations_;
  std::unique_ptr<LinearSolver> pcg_, direct_;
  MatrixProperties properties_;
  CscMatrix A_;
  mutable LinearSolverStats stats_;
};

}  // namespace

std::unique_ptr<LinearSolver> make_switching_solver(const IterativeSolveOptions& iterative, int max_iterations) {
  if (max_iterations < 1) throw InputError("make_switching_solver: max_iterations must be >= 1");
  return std::make_unique<SwitchingSolver>(iterative, max_iterations);
}

LinearSolverKind choose_linear_solver(int dofs, bool symmetric, bool adaptive_steps) {
  if (!symmetric || dofs < kCholmodMinDofs) return LinearSolverKind::klu;
  if (adaptive_steps && dofs >= kPcgMinDofs) return LinearSolverKind::pcg;
  return LinearSolverKind::cholmod;
}

IterativeSolveOptions adaptive_iterative_options(double rtol) {
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::jacobi;
  o.rtol = kAdaptiveLinearTolerance * rtol;
  return o;
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind, int dofs, bool symmetric,
                                                 bool adaptive_steps, KluOrdering ordering,
                                                 const IterativeSolveOptions& iterative) {
  if (kind == LinearSolverKind::automatic) {
    kind = choose_linear_solver(dofs, symmetric, adaptive_steps);
    if (kind == LinearSolverKind::pcg) return make_switching_solver(iterative);
  }
  switch (kind) {
    case LinearSolverKind::cholmod: return make_cholmod_solver();
    case LinearSolverKind::pcg: return make_pcg_solver(iterative);
    case LinearSolverKind::klu:
    case LinearSolverKind::automatic: break;
  }
  return make_klu_solver(ordering);
}

std::string linear_solver_name(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::automatic: return "auto";
    case LinearSolverKind::klu: return "klu";
    case LinearSolverKind::cholmod: return "cholmod";
    case LinearSolverKind::pcg: return "pcg";
  }
  return "?";
}

}  // namespace bbfem
