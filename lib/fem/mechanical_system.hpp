// The semi-discrete equations of motion over the free DOFs,
//   M a + D v + f(u) = f_ext(t),
// with Rayleigh damping D = alpha M + beta K_d only when asked for (K_d the
// rest stiffness for a linear material, the corotated stiffness J^T K0 J
// for a corotational or neo-Hookean one, so rigid motion is never damped), and
// the one effective matrix every integrator's Newton matrix reduces to,
//   A = alpha_M M + alpha_D D + alpha_K K(u),
// filled into the model's fixed CSC pattern.
//
// Time: f_ext(t) = sum_k s_k(t) F_k (loads scaled by time functions), and
// the clamped control points of a moving region follow their prescribed
// motion u_p(t) (prescribed_motion.hpp). They stay eliminated: with the full
// vectors split into free (f) and prescribed (p) parts, the free equations
// are
//   M_ff a_f + D_ff v_f + f_f(u_f, u_p) = f_ext,f - M_fp a_p - D_fp v_p,
// so the internal force of the free DOFs is evaluated at the full
// displacement (prescribed entries included) and the coupling terms
// M_fp a_p and D_fp v_p (v_p, a_p the exact derivatives of the motion) go
// into external_force(). A rotating D (corotational stiffness damping)
// couples through damping_force() instead, where the element rates hold v_p.
// set_time(t) evaluates all of this at t; every integrator calls it before
// it evaluates forces (implicit Euler at t_{n+1}, generalized-alpha at
// t_{n+1-alpha_f}, IDA and ARKODE in their callbacks at their t).
#pragma once

#include <bbfem/materials/material.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/time_function.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace bbfem {

/// How the system evaluates what the model's material defines (the
/// material itself, its parameters and its force, come from model.material).
struct MechanicalOptions {
  /// Tangent of a corotational material in every Newton matrix. The
  /// neo-Hookean material takes exact (dP/dF) or projected (dP/dF clamped
  /// to positive semidefinite per quadrature point); warped is an InputError.
  CorotationTangent tangent = CorotationTangent::exact;
  double damping_mass = 0;       // alpha of D = alpha M + beta K_d, >= 0
  double damping_stiffness = 0;  // beta, >= 0
};

/// Counters of the work done on the system, cumulative over its life.
struct MechanicalCounters {
  long force_evaluations = 0;    // f(u), with or without tangent
  long tangent_evaluations = 0;  // K(u)
  long rotation_updates = 0;     // evaluations that refreshed every element rotation
  long svd_fallbacks = 0;        // element evaluations that needed the SVD
  long singular_rotations = 0;   // element evaluations where R was not differentiable
  int last_svd_fallbacks = 0;    // in the latest evaluation
  int last_inverted = 0;         // elements with det F <= 0 in the latest evaluation
  int last_threads = 0;          // threads that ran the latest element loop
  double seconds_forces = 0;     // element forces, tangents and rotations
  double seconds_assembly = 0;   // scattering into the global vector / matrix
};

/// A load over the free DOFs scaled in time: scale(t) force.
struct TimedLoad {
  Eigen::VectorXd force;
  TimeFunction scale;
};

class MechanicalSystem {
 public:
  /// f_ext: external load over the free DOFs (constant in time). The
  /// system shares the model; the second form takes a model by value (move
  /// one in, or it is copied). Throws InputError for a load of the wrong
  /// size, negative damping, or the projected tangent with the paper force.
  /// The system starts at time 0.
  MechanicalSystem(std::shared_ptr<const Model> model, const MechanicalOptions& options, Eigen::VectorXd f_ext);
  MechanicalSystem(Model model, const MechanicalOptions& options, Eigen::VectorXd f_ext);
  /// f_ext(t) = sum_k loads[k].scale(t) loads[k].force.
  MechanicalSystem(std::shared_ptr<const Model> model, const MechanicalOptions& options,
                   std::vector<TimedLoad> loads);
  ~MechanicalSystem();
  MechanicalSystem(const MechanicalSystem&) = delete;
  MechanicalSystem& operator=(const MechanicalSystem&) = delete;

  int size() const { return model_->num_free(); }
  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& shared_model() const { return model_; }
  const MechanicalOptions& options() const { return options_; }
  bool has_damping() const { return options_.damping_mass != 0 || options_.damping_stiffness != 0; }
  /// Whether D depends on u (stiffness damping of a corotational or neo-Hookean material).
  bool damping_rotates() const { return !is_linear() && options_.damping_stiffness != 0; }
  /// Whether the internal force is linear in u (so K never changes).
  bool is_linear() const { return model_->material.model == MaterialSpec::Model::linear; }
  /// Whether the tangent K(u) is symmetric (every material but the
  /// corotational paper force).
  bool symmetric_tangent() const;
  /// The corotation settings in use (from the model's material and the options).
  CorotationOptions corotation() const;

  const CscMatrix& mass() const { return M_; }
  /// The rest stiffness over the free DOFs: assembled for a linear
  /// material (its K) or stiffness damping, empty (n = 0) otherwise.
  const CscMatrix& rest_stiffness() const { return K_rest_; }
  /// out = D(u) v (zero without damping). For corotational stiffness
  /// damping this is beta sum_e J_e^T K0_e J_e v_e with the rotations at u
  /// (the force of the dissipation potential 1/2 beta du/dt . K0 du/dt).
  void damping_force(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& out);
  /// The right-hand side of the free equations at time(): the scaled loads
  /// minus the motion's coupling M_fp a_p + D_fp v_p (the part of D that
  /// does not rotate; see the file comment).
  const Eigen::VectorXd& external_force() const { return f_ext_; }

  /// Evaluates the loads and the prescribed motion at t; at a kink of a
  /// time function its slopes (the prescribed velocity) are those of `side`.
  /// Every force, energy and full-vector function below refers to this time.
  void set_time(double t, Side side = Side::after);
  double time() const { return time_; }
  /// For a static solve at time(): the prescribed displacement scaled by s
  /// (a load factor), no inertial or damping coupling, external_force() the
  /// loads alone.
  void set_static_motion(double s);
  /// Whether some clamped control points move.
  bool has_motion() const { return !model_->motion.empty(); }
  /// Whether f_ext or the motion changes in time.
  bool time_dependent() const { return !breakpoints_.empty(); }
  /// The kinks of the loads' time functions and of the motion, sorted: an
  /// adaptive integrator stops and restarts there.
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  /// The loads (free DOFs) and their time functions.
  const std::vector<TimedLoad>& loads() const { return loads_; }

  /// Full-length vectors (3 entries per control point, clamped ones
  /// included) at time t from the free ones: the prescribed displacement,
  /// velocity and acceleration of moving clamps in their entries, zero at
  /// the other clamps (slopes of `side` at a kink).
  Eigen::VectorXd full_displacement(double t, const Eigen::VectorXd& u) const;
  Eigen::VectorXd full_velocity(double t, const Eigen::VectorXd& v, Side side = Side::after) const;
  Eigen::VectorXd full_acceleration(double t, const Eigen::VectorXd& a, Side side = Side::after) const;

  /// Internal force f(u). Refreshes the element rotations of a rotating
  /// material. Throws StateError where f cannot be evaluated (not finite; a
  /// neo-Hookean element with J <= 0 at a quadrature point).
  void internal_force(const Eigen::VectorXd& u, Eigen::VectorXd& f);
  /// f(u) and its tangent K = df/du in the model's pattern. When D depends
  /// on u, also refreshes D to D(u) for effective_matrix.
  void internal_force_and_tangent(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix& K);
  /// The same with the given tangent of a corotational material instead of
  /// options().tangent (e.g. semidefinite_tangent() for a scheme whose
  /// Newton matrix must be positive definite); a linear material ignores it.
  /// Throws InputError for the projected or semidefinite tangent with the
  /// paper force.
  void internal_force_and_tangent(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix& K,
                                  CorotationTangent tangent);
  /// A positive semidefinite element matrix for the configured tangent: the
  /// configured one when it is warped or projected; for exact, semidefinite
  /// (the consistent force: warped for inverted elements, elsewhere the
  /// Hessian, clamped where it is indefinite) or warped (the paper force,
  /// whose Jacobian is not symmetric); for the neo-Hookean material,
  /// projected (dP/dF clamped per quadrature point).
  CorotationTangent semidefinite_tangent() const;

  /// The size of the terms the internal force sums, the scale of its
  /// round-off (for Newton's absolute test): sqrt(sum_e (|K0_e|_F |x_e|)^2)
  /// for a corotational material, x_e the element's control-point
  /// positions (the corotated displacement R^T x - X cancels positions, so
  /// an element force carries an error of about eps |K0_e| |x_e|), and
  /// || |K| |u| || (entrywise absolute values) for a linear one.
  double internal_force_scale(const Eigen::VectorXd& u) const;

  /// A = alpha_M M + alpha_D D + alpha_K K, with K from
  /// internal_force_and_tangent and D at the state of that call (the
  /// derivative of D(u) v with respect to u, of order beta |v|, is left
  /// out: a modified Newton for damped corotational scenes); A takes the
  /// model's pattern.
  void effective_matrix(double alpha_M, double alpha_D, double alpha_K, const CscMatrix& K,
                        CscMatrix& A) const;

  /// Power dissipated by damping, v . D(u) v.
  double dissipation_power(const Eigen::VectorXd& u, const Eigen::VectorXd& v);

  /// r = M a + D v + f(u) - f_ext.
  void residual(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                Eigen::VectorXd& r);

  /// 1/2 v.M v of the whole body (the moving clamps' velocity at time() included).
  double kinetic_energy(const Eigen::VectorXd& v) const;
  /// Linear momentum int rho v and angular momentum int rho x x v about the
  /// origin (x = X + u), exact for the BB fields: sum_ij M_ij x_i x v_j.
  struct Momentum {
    Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  };
  Momentum momentum(const Eigen::VectorXd& u, const Eigen::VectorXd& v) const;
  /// Elastic energy of the material at u: 1/2 u.K u (linear),
  /// sum_e 1/2 (R^T x - X).K0 (R^T x - X) (corotational), or the quadrature
  /// of W(F) (neo-Hookean; +infinity where J <= 0 at a quadrature point).
  double elastic_energy(const Eigen::VectorXd& u) const;

  /// det F of every element's corner deformation at u (free DOFs).
  std::vector<double> det_F(const Eigen::VectorXd& u) const;

  const MechanicalCounters& counters() const { return counters_; }

  /// Per-element evaluations for outputs (stresses, reactions), on vectors
  /// over ALL DOFs (3 per control point, clamped ones included), not
  /// counted in counters(). Element vectors have 3N entries in local node
  /// order (model().space.nodes(e)).
  /// The internal force of element e at displacement u_full.
  Eigen::VectorXd element_force(int e, const Eigen::VectorXd& u_full) const;
  /// The damping force D_e(u) v_e of element e (alpha M_e + beta K_d,e; zero
  /// without damping).
  Eigen::VectorXd element_damping_force(int e, const Eigen::VectorXd& u_full, const Eigen::VectorXd& v_full) const;
  /// The material's Cauchy stress and strain in element e at displacement
  /// u_full, at each of the barycentric points.
  std::vector<StressStrain> element_stress_strain(int e, const Eigen::VectorXd& u_full,
                                                  const std::vector<Eigen::Vector4d>& points) const;

 private:
  template <int P>
  void evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix* K, CorotationTangent tangent);
  /// beta sum_e Kd_e(u): into D_ (as values over the pattern) when D is
  /// given, and times v into out when out is given.
  template <int P>
  void evaluate_damping(const Eigen::VectorXd& u, const Eigen::VectorXd* v, Eigen::VectorXd* out,
                        std::vector<double>* D);

  /// u or v over all DOFs with the prescribed values at time() (u: up_, v: vp_).
  Eigen::VectorXd with_prescribed(const Eigen::VectorXd& free, const Eigen::VectorXd& prescribed) const;

  std::shared_ptr<const Model> model_;
  MechanicalOptions options_;
  std::vector<TimedLoad> loads_;
  std::vector<double> breakpoints_;
  double time_ = 0;
  Eigen::VectorXd f_ext_;
  // Moving clamps: their displacement, velocity, acceleration at time_ (full
  // length), and the couplings of the free rows to the full columns.
  Eigen::VectorXd up_, vp_, ap_;
  Eigen::SparseMatrix<double> M_fp_, K_fp_;  // K_fp_ for a linear material only
  CscMatrix M_;
  CscMatrix K_rest_;  // assembled only when needed: linear material or stiffness damping
  std::vector<double> damping_values_;  // D in the pattern (at the latest tangent when it rotates), or empty
  struct Rest;      // per-element rest data for the element-wise materials
  std::unique_ptr<Rest> rest_;
  void couple_motion();  // builds M_fp_ and K_fp_
  std::vector<double> element_vectors_;  // scratch: 3N entries per element, gathered into global vectors
  MechanicalCounters counters_;
};

}  // namespace bbfem
