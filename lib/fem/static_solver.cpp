#include <bbfem/fem/static_solver.hpp>

#include <bbfem/util/timer.hpp>

namespace bbfem {

StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver) {
  StaticResult r;
  Timer t;
  CscMatrix K;
  assemble_stiffness(model, K);
  r.seconds_assembly = t.seconds();
  t.reset();
  solver.analyze(K);
  solver.factor(K);
  r.seconds_factorization = t.seconds();
  t.reset();
  r.u = f;
  solver.solve(r.u);
  r.seconds_solve = t.seconds();
  Eigen::VectorXd residual;
  K.multiply(r.u, residual);
  residual -= f;
  r.residual_norm = residual.norm();
  const double fn = f.norm();
  r.relative_residual = fn > 0 ? r.residual_norm / fn : r.residual_norm;
  return r;
}

}  // namespace bbfem
