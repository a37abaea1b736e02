#include <bbfem/fem/mechanical_system.hpp>

#include <bbfem/fem/degree.hpp>
#include <bbfem/materials/neo_hookean.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/parallel.hpp>
#include <bbfem/util/timer.hpp>

#include <Eigen/Geometry>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <array>

#include <cmath>
#include <stdexcept>

namespace bbfem {

namespace {
template <int P>
constexpr int kN = kNodes<P>;
}

struct MechanicalSystem::Rest {
  std::vector<ElementRest<4>> p1;
  std::vector<ElementRest<10>> p2;
  std::unique_ptr<Material<4>> material1;
  std::unique_ptr<Material<10>> material2;
  /// The material with another tangent than the configured one, made when
  /// first asked for (index: CorotationTangent).
  std::array<std::unique_ptr<Material<4>>, 4> other1;
  std::array<std::unique_ptr<Material<10>>, 4> other2;
  std::vector<double> k0_norm;  // |K0_e|_F per element

  template <int P>
  std::vector<ElementRest<kN<P>>>& elements() {
    if constexpr (P == 1) return p1; else return p2;
  }
  template <int P>
  const Material<kN<P>>& material() const {
    if constexpr (P == 1) return *material1; else return *material2;
  }
  template <int P>
  std::unique_ptr<Material<kN<P>>>& other(CorotationTangent t) {
    if constexpr (P == 1) return other1[static_cast<int>(t)]; else return other2[static_cast<int>(t)];
  }
  /// Element e's rest data: the kept one, or (the linear material keeps
  /// none) made in `scratch` from the model, K0 only when with_K0.
  template <int P>
  const ElementRest<kN<P>>& element(const Model& m, int e, ElementRest<kN<P>>& scratch, bool with_K0) const {
    const std::vector<ElementRest<kN<P>>>* kept;
    if constexpr (P == 1) kept = &p1; else kept = &p2;
    if (!kept->empty()) return (*kept)[e];
    const ElementData& d = m.elements[e];
    if (with_K0) scratch.K0 = stiffness_matrix<P>(d.geometry, d.lame);
    else scratch.K0.setZero();
    for (int i = 0; i < kN<P>; ++i) scratch.X.template segment<3>(3 * i) = m.space.rest_positions[m.space.nodes(e)[i]];
    scratch.grad_lambda = d.geometry.grad_lambda;
    scratch.lambda = d.lame.lambda;
    scratch.mu = d.lame.mu;
    return scratch;
  }
};

namespace {
/// Tangents that clamp the symmetric Hessian, which only the consistent force has.
bool needs_consistent(CorotationTangent t) {
  return t == CorotationTangent::projected || t == CorotationTangent::semidefinite;
}

/// The material of the spec with the tangent of `corotation` (for the
/// neo-Hookean one: projected and semidefinite both mean dP/dF clamped to
/// positive semidefinite at every quadrature point; warped is refused by
/// check_tangent).
template <int N>
std::unique_ptr<Material<N>> make_material(const MaterialSpec& material, const CorotationOptions& corotation) {
  if (material.model == MaterialSpec::Model::corotational)
    return std::make_unique<CorotationalMaterial<N>>(corotation);
  if (material.model == MaterialSpec::Model::neo_hookean) {
    NeoHookeanOptions o;
    o.projected_tangent = corotation.tangent != CorotationTangent::exact;
    o.inversion_threshold = corotation.inversion_threshold;
    return std::make_unique<NeoHookeanMaterial<N>>(o);
  }
  return std::make_unique<LinearMaterial<N>>();
}

/// The warped tangent R K0 R^T is the corotational material's alone; the
/// clamped Hessians need the consistent corotational force.
void check_tangent(const MaterialSpec& material, CorotationTangent t) {
  if (material.model == MaterialSpec::Model::neo_hookean && t == CorotationTangent::warped)
    throw InputError("MechanicalSystem: the warped tangent applies only to the corotational material (neo-Hookean: "
                     "exact or projected)");
  if (needs_consistent(t) && material.model == MaterialSpec::Model::corotational &&
      material.corotation == CorotationForce::paper)
    throw InputError("MechanicalSystem: the projected and semidefinite tangents need the consistent corotational force");
}

std::shared_ptr<const Model> require_model(std::shared_ptr<const Model> model) {
  if (!model) throw InputError("MechanicalSystem: the model is null");
  return model;
}

/// Gives A the shape of `pattern` (a copy the first time) and the values
/// `values` (zeros when null). Every matrix a MechanicalSystem fills has the
/// model's one pattern, so after the first call only values move: no copy
/// of the index arrays on the Newton path.
void take_pattern(const CscMatrix& pattern, const std::vector<double>* values, CscMatrix& A) {
  if (A.n != pattern.n || A.row_index.size() != pattern.row_index.size()) A = pattern;
  if (values) A.values = *values;
  else A.set_zero();
}


/// sum_e term(e): the terms in parallel, added in element order (the
/// serial loop's sum, with any thread count).
template <typename Term>
double sum_over_elements(int ne, const Term& term) {
  std::vector<double> terms(ne);
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
  for (int e = 0; e < ne; ++e) terms[e] = term(e);
  double sum = 0;
  for (double t : terms) sum += t;
  return sum;
}

/// Positions X + u of element e's nodes; u holds all DOFs.
template <int N>
NodeVector<N> element_positions(const Model& m, int e, const NodeVector<N>& X, const Eigen::VectorXd& u_full) {
  NodeVector<N> x = X;
  const int* nodes = m.space.nodes(e);
  for (int i = 0; i < N; ++i) x.template segment<3>(3 * i) += u_full.segment<3>(3 * nodes[i]);
  return x;
}
}  // namespace

MechanicalSystem::MechanicalSystem(Model model, const MechanicalOptions& options, Eigen::VectorXd f_ext)
    : MechanicalSystem(std::make_shared<const Model>(std::move(model)), options, std::move(f_ext)) {}

MechanicalSystem::MechanicalSystem(std::shared_ptr<const Model> shared, const MechanicalOptions& options,
                                   Eigen::VectorXd f_ext)
    : MechanicalSystem(std::move(shared), options, std::vector<TimedLoad>{TimedLoad{std::move(f_ext), TimeFunction()}}) {}

MechanicalSystem::MechanicalSystem(std::shared_ptr<const Model> shared, const MechanicalOptions& options,
                                   std::vector<TimedLoad> loads)
    : model_(require_model(std::move(shared))), options_(options), loads_(std::move(loads)),
      rest_(std::make_unique<Rest>()) {
  const Model& model = *model_;
  for (const TimedLoad& load : loads_)
    if (load.force.size() != model.num_free())
      throw InputError("MechanicalSystem: the external force has " + std::to_string(load.force.size()) +
                       " entries, the model " + std::to_string(model.num_free()) + " free DOFs");
  {
    std::vector<std::vector<double>> lists{model.motion.breakpoints()};
    for (const TimedLoad& load : loads_) lists.push_back(load.scale.breakpoints());
    breakpoints_ = merge_breakpoints(lists);
  }
  if (!(options.damping_mass >= 0) || !(options.damping_stiffness >= 0))
    throw InputError("MechanicalSystem: damping coefficients must be >= 0");
  check_tangent(model.material, options.tangent);
  assemble_mass(model, M_);
  if (is_linear()) assemble_stiffness(model, K_rest_);
  if (has_damping()) {
    // The rest value of D; a rotating D is refreshed with every tangent.
    CscMatrix K_damp;
    if (options.damping_stiffness != 0) {
      if (is_linear()) K_damp = K_rest_;
      else assemble_stiffness(model, K_damp);
    }
    damping_values_.assign(M_.values.size(), 0.0);
    for (std::size_t k = 0; k < M_.values.size(); ++k)
      damping_values_[k] = options.damping_mass * M_.values[k] +
                           (options.damping_stiffness != 0 ? options.damping_stiffness * K_damp.values[k] : 0.0);
  }
  if (has_motion()) couple_motion();
  set_time(0.0);
  if (is_linear()) {
    // f = K_rest u: no element-wise rest data kept; the material serves the
    // per-element output evaluations (element_force, element_stress_strain).
    if (model.degree() == 1) rest_->material1 = make_material<4>(model.material, corotation());
    else rest_->material2 = make_material<10>(model.material, corotation());
    return;
  }
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    auto& rest = rest_->elements<p>();
    rest.resize(model.mesh.num_tets());
    rest_->k0_norm.resize(model.mesh.num_tets());
    const int ne = model.mesh.num_tets();
    const bool quadrature = model.material.model == MaterialSpec::Model::neo_hookean;
    const int rule = model.material.quadrature_degree >= 0 ? model.material.quadrature_degree
                                                            : default_quadrature_degree(p);
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
    for (int e = 0; e < ne; ++e) {
      const ElementData& d = model.elements[e];
      if (quadrature) rest[e].quadrature = element_quadrature<N>(tet_rule(rule), d.geometry.grad_lambda, d.geometry.volume);
      rest[e].K0 = stiffness_matrix<p>(d.geometry, d.lame);
      rest_->k0_norm[e] = rest[e].K0.norm();
      for (int i = 0; i < N; ++i) rest[e].X.template segment<3>(3 * i) = model.space.rest_positions[model.space.nodes(e)[i]];
      rest[e].grad_lambda = d.geometry.grad_lambda;
      rest[e].lambda = d.lame.lambda;
      rest[e].mu = d.lame.mu;
    }
    if constexpr (p == 1) rest_->material1 = make_material<4>(model.material, corotation()); else rest_->material2 = make_material<10>(model.material, corotation());
  });
}

MechanicalSystem::~MechanicalSystem() = default;

void MechanicalSystem::couple_motion() {
  // The free rows of M and (linear material) K against the moving clamps'
  // full columns, element by element; built once, so triplets are fine.
  const Model& m = *model_;
  const int full = 3 * m.space.num_control_points();
  std::vector<Eigen::Triplet<double>> mass, stiffness;
  with_degree(m.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    for (int e = 0; e < m.mesh.num_tets(); ++e) {
      const int* nodes = m.space.nodes(e);
      bool touches = false;
      for (int i = 0; i < N; ++i) touches = touches || m.motion.moves(nodes[i]);
      if (!touches) continue;
      const ElementData& d = m.elements[e];
      const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
      ElementMatrix<p> Ke;
      if (is_linear()) Ke = stiffness_matrix<p>(d.geometry, d.lame);
      for (int i = 0; i < N; ++i)
        for (int ci = 0; ci < 3; ++ci) {
          const int row = m.dofs(nodes[i], ci);
          if (row < 0) continue;
          for (int j = 0; j < N; ++j) {
            if (!m.motion.moves(nodes[j])) continue;
            mass.emplace_back(row, 3 * nodes[j] + ci, Me(i, j));
            if (is_linear())
              for (int cj = 0; cj < 3; ++cj) stiffness.emplace_back(row, 3 * nodes[j] + cj, Ke(3 * i + ci, 3 * j + cj));
          }
        }
    }
  });
  M_fp_.resize(size(), full);
  M_fp_.setFromTriplets(mass.begin(), mass.end());
  if (is_linear()) {
    K_fp_.resize(size(), full);
    K_fp_.setFromTriplets(stiffness.begin(), stiffness.end());
  }
}

void MechanicalSystem::set_time(double t, Side side) {
  time_ = t;
  f_ext_.setZero(size());
  for (const TimedLoad& load : loads_) {
    const double s = load.scale.value(t);
    if (s != 0) f_ext_ += s * load.force;
  }
  if (!has_motion()) return;
  const Model& m = *model_;
  const int full = 3 * m.space.num_control_points();
  up_.setZero(full);
  vp_.setZero(full);
  ap_.setZero(full);
  m.motion.evaluate(t, side, m.space.rest_positions, &up_, &vp_, &ap_);
  // The coupling of the free equations to the prescribed rates (file comment).
  f_ext_ -= M_fp_ * ap_;
  if (options_.damping_mass != 0) f_ext_ -= options_.damping_mass * (M_fp_ * vp_);
  if (options_.damping_stiffness != 0 && !damping_rotates()) f_ext_ -= options_.damping_stiffness * (K_fp_ * vp_);
}

void MechanicalSystem::set_static_motion(double s) {
  set_time(time_);
  if (!has_motion()) return;
  f_ext_.setZero(size());
  for (const TimedLoad& load : loads_) {
    const double scale = load.scale.value(time_);
    if (scale != 0) f_ext_ += scale * load.force;
  }
  up_ *= s;
  vp_.setZero();
  ap_.setZero();
}

Eigen::VectorXd MechanicalSystem::with_prescribed(const Eigen::VectorXd& free, const Eigen::VectorXd& prescribed) const {
  Eigen::VectorXd full = expand_from_free(*model_, free);
  if (has_motion()) full += prescribed;
  return full;
}

Eigen::VectorXd MechanicalSystem::full_displacement(double t, const Eigen::VectorXd& u) const {
  Eigen::VectorXd full = expand_from_free(*model_, u);
  model_->motion.evaluate(t, Side::after, model_->space.rest_positions, &full, nullptr, nullptr);
  return full;
}

Eigen::VectorXd MechanicalSystem::full_velocity(double t, const Eigen::VectorXd& v, Side side) const {
  Eigen::VectorXd full = expand_from_free(*model_, v);
  model_->motion.evaluate(t, side, model_->space.rest_positions, nullptr, &full, nullptr);
  return full;
}

Eigen::VectorXd MechanicalSystem::full_acceleration(double t, const Eigen::VectorXd& a, Side side) const {
  Eigen::VectorXd full = expand_from_free(*model_, a);
  model_->motion.evaluate(t, side, model_->space.rest_positions, nullptr, nullptr, &full);
  return full;
}

CorotationOptions MechanicalSystem::corotation() const {
  CorotationOptions o;
  o.inversion_threshold = model_->material.inversion_threshold;
  o.force = model_->material.corotation;
  o.tangent = options_.tangent;
  return o;
}

bool MechanicalSystem::symmetric_tangent() const {
  return model_->material.model != MaterialSpec::Model::corotational ||
         model_->material.corotation == CorotationForce::consistent;
}

void MechanicalSystem::damping_force(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out.setZero(size());
  if (!has_damping()) return;
  if (!damping_rotates()) {
    // D is symmetric: entry c of D v gathered from column c, in parallel.
#pragma omp parallel for schedule(static) if (M_.nonzeros() >= kMinParallelNonzeros)
    for (int c = 0; c < M_.n; ++c) {
      double sum = 0;
      for (int k = M_.col_start[c]; k < M_.col_start[c + 1]; ++k) sum += damping_values_[k] * v[M_.row_index[k]];
      out[c] = sum;
    }
    return;
  }
  if (options_.damping_mass != 0) M_.multiply_add(options_.damping_mass, v, out);
  with_degree(model_->degree(), [&](auto P) { evaluate_damping<decltype(P)::value>(u, &v, &out, nullptr); });
}

double MechanicalSystem::dissipation_power(const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
  if (!has_damping()) return 0;
  Eigen::VectorXd Dv;
  damping_force(u, v, Dv);
  return v.dot(Dv);
}

template <int P>
void MechanicalSystem::evaluate_damping(const Eigen::VectorXd& u, const Eigen::VectorXd* v, Eigen::VectorXd* out,
                                        std::vector<double>* D) {
  constexpr int N = kN<P>;
  const Model& m = *model_;
  const auto& rest = rest_->elements<P>();
  const Material<N>& material = rest_->material<P>();
  Timer timer;
  const Eigen::VectorXd u_full = with_prescribed(u, up_);
  const Eigen::VectorXd v_full = v ? with_prescribed(*v, vp_) : Eigen::VectorXd();
  const double beta = options_.damping_stiffness, alpha = options_.damping_mass;
  CscMatrix Dm;
  if (D) take_pattern(m.pattern, nullptr, Dm);
  if (out) element_vectors_.resize(static_cast<std::size_t>(m.mesh.num_tets()) * 3 * N);
  const auto element = [&](int e, NodeMatrix<N>& Kd, NodeVector<N>& ve) {
    const NodeVector<N> x = element_positions<N>(m, e, rest[e].X, u_full);
    material.damping_stiffness(rest[e], x, Kd);
    if (out) {
      const int* nodes = m.space.nodes(e);
      for (int i = 0; i < N; ++i) ve.template segment<3>(3 * i) = v_full.segment<3>(3 * nodes[i]);
      Eigen::Map<NodeVector<N>>(element_vectors_.data() + static_cast<std::size_t>(e) * 3 * N).noalias() =
          beta * (Kd * ve);
    }
    if (D) scatter_add(m.space, m.dofs, m.scatter, e, Kd, beta, Dm);
  };
  const ElementColouring& colours = m.colouring;
  const int ne = m.mesh.num_tets(), nnz = static_cast<int>(M_.values.size());
#pragma omp parallel if (ne >= kMinParallelElements)
  {
    NodeMatrix<N> Kd;
    NodeVector<N> ve;
    if (D) {
#pragma omp for schedule(static)
      for (int k = 0; k < nnz; ++k) Dm.values[k] = alpha * M_.values[k];
      // Colour by colour into the matrix (see parallel_assembly.hpp).
      for (int c = 0; c < colours.num_colours(); ++c) {
#pragma omp for schedule(dynamic, 1)
        for (int b = colours.colour_start[c]; b < colours.colour_start[c + 1]; ++b)
          for (int q = colours.block_start[b]; q < colours.block_start[b + 1]; ++q) element(colours.elements[q], Kd, ve);
      }
    } else {
#pragma omp for schedule(static)
      for (int e = 0; e < ne; ++e) element(e, Kd, ve);
    }
    if (out) gather_add(m.incidence, m.dofs, element_vectors_, *out);
  }
  if (D) D->swap(Dm.values);
  counters_.seconds_forces += timer.seconds();
}

template <int P>
void MechanicalSystem::evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix* K,
                                CorotationTangent tangent) {
  constexpr int N = kN<P>;
  const Model& m = *model_;
  const auto& rest = rest_->elements<P>();
  const Material<N>* chosen = &rest_->material<P>();
  if (K && tangent != options_.tangent) {
    auto& other = rest_->other<P>(tangent);
    if (!other) {
      CorotationOptions o = corotation();
      o.tangent = tangent;
      other = make_material<N>(m.material, o);
    }
    chosen = other.get();
  }
  const Material<N>& material = *chosen;
  Timer phase;
  const Eigen::VectorXd u_full = with_prescribed(u, up_);
  f.setZero(size());
  if (K && (K->n != m.pattern.n || K->row_index.size() != m.pattern.row_index.size())) *K = m.pattern;
  const int ne = m.mesh.num_tets();
  element_vectors_.resize(static_cast<std::size_t>(ne) * 3 * N);
  double* fe_all = element_vectors_.data();
  int svd = 0, inverted = 0, singular = 0, undefined = 0, first_undefined = ne, threads = 1;
  // Thread-summed element-kernel and scatter times, to split the element
  // loop's wall time between seconds_forces and seconds_assembly.
  double t_kernel = 0, t_scatter = 0, seconds_elements = 0;
#pragma omp parallel if (ne >= kMinParallelElements) \
    reduction(+ : svd, inverted, singular, undefined, t_kernel, t_scatter) reduction(min : first_undefined)
  {
    // Defined inside the region: it counts into this thread's copies.
    const auto element = [&](int e, NodeVector<N>& fe, NodeMatrix<N>* Ke) {
      const NodeVector<N> x = element_positions<N>(m, e, rest[e].X, u_full);
      const MaterialEvaluation ev = material.force(rest[e], x, fe, Ke);
      Eigen::Map<NodeVector<N>>(fe_all + static_cast<std::size_t>(e) * 3 * N) = fe;
      svd += ev.used_svd;
      inverted += ev.det_F <= 0;
      singular += ev.rotation_singular;
      if (ev.undefined) {
        ++undefined;
        first_undefined = std::min(first_undefined, e);
      }
    };
#ifdef _OPENMP
#pragma omp master
    threads = omp_get_num_threads();
#endif
    NodeVector<N> fe;
    if (!K) {
      // Forces alone: each element writes its own slice of the buffer, so
      // plain element order in contiguous chunks, no colours.
#pragma omp for schedule(static)
      for (int e = 0; e < ne; ++e) element(e, fe, nullptr);
    } else {
      NodeMatrix<N> Ke;
      const int nnz = K->nonzeros();
#pragma omp for schedule(static)
      for (int k = 0; k < nnz; ++k) K->values[k] = 0;
      const ElementColouring& colours = m.colouring;
      for (int c = 0; c < colours.num_colours(); ++c) {
#pragma omp for schedule(dynamic, 1)
        for (int b = colours.colour_start[c]; b < colours.colour_start[c + 1]; ++b)
          for (int q = colours.block_start[b]; q < colours.block_start[b + 1]; ++q) {
            const int e = colours.elements[q];
            Timer timer;
            element(e, fe, &Ke);
            t_kernel += timer.seconds();
            timer.reset();
            scatter_add(m.space, m.dofs, m.scatter, e, Ke, 1.0, *K);
            t_scatter += timer.seconds();
          }
      }
    }
    // The omp for above ended with a barrier: every element vector is in.
#pragma omp master
    seconds_elements = phase.seconds();
    gather_add(m.incidence, m.dofs, element_vectors_, f);
  }
  if (undefined > 0)
    throw StateError("neo-Hookean: J = det F <= 0 at a quadrature point of " + std::to_string(undefined) +
                     " element(s) (the first: element " + std::to_string(first_undefined) + ")");
  if (!f.allFinite()) throw StateError("internal force is not finite");
  // Wall times: the element loop's split by the threads' shares of kernel
  // and scatter time (all kernel without a tangent), then the gather.
  const double seconds_total = phase.seconds();
  const double kernel_share = K && t_kernel + t_scatter > 0 ? t_kernel / (t_kernel + t_scatter) : 1.0;
  ++counters_.force_evaluations;
  if (K) ++counters_.tangent_evaluations;
  if (material.rotates()) ++counters_.rotation_updates;
  counters_.svd_fallbacks += svd;
  counters_.singular_rotations += singular;
  counters_.last_svd_fallbacks = svd;
  counters_.last_inverted = inverted;
  counters_.last_threads = threads;
  counters_.seconds_forces += kernel_share * seconds_elements;
  counters_.seconds_assembly += seconds_total - kernel_share * seconds_elements;
}

void MechanicalSystem::internal_force(const Eigen::VectorXd& u, Eigen::VectorXd& f) {
  if (is_linear()) {
    Timer timer;
    K_rest_.multiply_transposed(u, f);  // K is symmetric: the same sums as K u, gathered in parallel
    if (has_motion()) f += K_fp_ * up_;
    ++counters_.force_evaluations;
    counters_.seconds_assembly += timer.seconds();
    return;
  }
  with_degree(model_->degree(), [&](auto P) { evaluate<decltype(P)::value>(u, f, nullptr, options_.tangent); });
}

void MechanicalSystem::internal_force_and_tangent(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix& K) {
  internal_force_and_tangent(u, f, K, options_.tangent);
}

void MechanicalSystem::internal_force_and_tangent(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix& K,
                                                  CorotationTangent tangent) {
  if (is_linear()) {
    internal_force(u, f);
    take_pattern(K_rest_, &K_rest_.values, K);
    ++counters_.tangent_evaluations;
    return;
  }
  check_tangent(model_->material, tangent);
  with_degree(model_->degree(), [&](auto P) {
    evaluate<decltype(P)::value>(u, f, &K, tangent);
    if (damping_rotates()) evaluate_damping<decltype(P)::value>(u, nullptr, nullptr, &damping_values_);
  });
}

CorotationTangent MechanicalSystem::semidefinite_tangent() const {
  if (options_.tangent != CorotationTangent::exact) return options_.tangent;
  if (model_->material.model == MaterialSpec::Model::neo_hookean) return CorotationTangent::projected;
  return model_->material.corotation == CorotationForce::consistent ? CorotationTangent::semidefinite
                                                                      : CorotationTangent::warped;
}

double MechanicalSystem::internal_force_scale(const Eigen::VectorXd& u) const {
  if (is_linear()) {
    // || |K| |u| ||, K symmetric: column c of |K| |u| gathered from column c.
    Eigen::VectorXd s(size());
    const CscMatrix& K = K_rest_;
#pragma omp parallel for schedule(static) if (K.nonzeros() >= kMinParallelNonzeros)
    for (int c = 0; c < K.n; ++c) {
      double sum = 0;
      for (int k = K.col_start[c]; k < K.col_start[c + 1]; ++k) sum += std::abs(K.values[k] * u[K.row_index[k]]);
      s[c] = sum;
    }
    return s.norm();
  }
  const Eigen::VectorXd u_full = with_prescribed(u, up_);
  return with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    const auto& rest = rest_->elements<p>();
    const auto term = [&](int e) {
      const double m = rest_->k0_norm[e] * element_positions<N>(*model_, e, rest[e].X, u_full).norm();
      return m * m;
    };
    return std::sqrt(sum_over_elements(model_->mesh.num_tets(), term));
  });
}

void MechanicalSystem::effective_matrix(double aM, double aD, double aK, const CscMatrix& K, CscMatrix& A) const {
  if (A.n != M_.n || A.row_index.size() != M_.row_index.size()) A = model_->pattern;
  const bool damped = has_damping() && aD != 0;
  const int nnz = A.nonzeros();
#pragma omp parallel for schedule(static) if (nnz >= kMinParallelNonzeros)
  for (int k = 0; k < nnz; ++k)
    A.values[k] = aM * M_.values[k] + aK * K.values[k] + (damped ? aD * damping_values_[k] : 0.0);
}

void MechanicalSystem::residual(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                Eigen::VectorXd& r) {
  internal_force(u, r);
  M_.multiply_add(1.0, a, r);
  if (has_damping()) {
    Eigen::VectorXd dv;
    damping_force(u, v, dv);
    r += dv;
  }
  r -= f_ext_;
}

double MechanicalSystem::kinetic_energy(const Eigen::VectorXd& v) const {
  if (has_motion()) {
    // Element by element over the full velocity, moving clamps included.
    const Eigen::VectorXd v_full = with_prescribed(v, vp_);
    return with_degree(model_->degree(), [&](auto P) {
      constexpr int p = decltype(P)::value;
      constexpr int N = kN<p>;
      return sum_over_elements(model_->mesh.num_tets(), [&](int e) {
        const ElementData& d = model_->elements[e];
        const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
        const int* nodes = model_->space.nodes(e);
        double sum = 0;
        for (int i = 0; i < N; ++i)
          for (int j = 0; j < N; ++j) sum += Me(i, j) * v_full.segment<3>(3 * nodes[i]).dot(v_full.segment<3>(3 * nodes[j]));
        return 0.5 * sum;
      });
    });
  }
  Eigen::VectorXd Mv;
  M_.multiply(v, Mv);
  return 0.5 * v.dot(Mv);
}

MechanicalSystem::Momentum MechanicalSystem::momentum(const Eigen::VectorXd& u, const Eigen::VectorXd& v) const {
  const Eigen::VectorXd u_full = with_prescribed(u, up_), v_full = with_prescribed(v, vp_);
  const int ne = model_->mesh.num_tets();
  // Per-element momenta in parallel, summed in element order.
  std::vector<Momentum> parts(ne);
  with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
    for (int e = 0; e < ne; ++e) {
      const ElementData& d = model_->elements[e];
      const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
      const int* nodes = model_->space.nodes(e);
      Momentum& me = parts[e];
      for (int j = 0; j < N; ++j) {
        const Eigen::Vector3d vj = v_full.segment<3>(3 * nodes[j]);
        Eigen::Vector3d Mx = Eigen::Vector3d::Zero();  // sum_i M_ij x_i
        for (int i = 0; i < N; ++i)
          Mx += Me(i, j) * (model_->space.rest_positions[nodes[i]] + u_full.segment<3>(3 * nodes[i]));
        me.linear += Me.col(j).sum() * vj;
        me.angular += Mx.cross(vj);
      }
    }
  });
  Momentum m;
  for (const Momentum& me : parts) {
    m.linear += me.linear;
    m.angular += me.angular;
  }
  return m;
}

double MechanicalSystem::elastic_energy(const Eigen::VectorXd& u) const {
  if (is_linear() && has_motion()) {
    // 1/2 u.K u over all DOFs, element by element (the moving clamps' u included).
    const Eigen::VectorXd u_full = with_prescribed(u, up_);
    return with_degree(model_->degree(), [&](auto P) {
      constexpr int p = decltype(P)::value;
      constexpr int N = kN<p>;
      return sum_over_elements(model_->mesh.num_tets(), [&](int e) {
        const ElementData& d = model_->elements[e];
        const ElementMatrix<p> Ke = stiffness_matrix<p>(d.geometry, d.lame);
        NodeVector<N> ue;
        const int* nodes = model_->space.nodes(e);
        for (int i = 0; i < N; ++i) ue.template segment<3>(3 * i) = u_full.segment<3>(3 * nodes[i]);
        return 0.5 * ue.dot(Ke * ue);
      });
    });
  }
  if (is_linear()) {
    Eigen::VectorXd Ku;
    K_rest_.multiply_transposed(u, Ku);  // K symmetric
    return 0.5 * u.dot(Ku);
  }
  const Eigen::VectorXd u_full = with_prescribed(u, up_);
  return with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    const auto& rest = rest_->elements<p>();
    const auto& material = rest_->material<p>();
    return sum_over_elements(model_->mesh.num_tets(), [&](int e) {
      return material.energy(rest[e], element_positions<N>(*model_, e, rest[e].X, u_full));
    });
  });
}

std::vector<double> MechanicalSystem::det_F(const Eigen::VectorXd& u) const {
  const Eigen::VectorXd u_full = with_prescribed(u, up_);
  const int ne = model_->mesh.num_tets();
  std::vector<double> out(ne);
#pragma omp parallel for schedule(static) if (ne >= kMinParallelElements)
  for (int e = 0; e < ne; ++e) out[e] = corner_deformation_gradient(*model_, e, u_full).determinant();
  return out;
}

Eigen::VectorXd MechanicalSystem::element_force(int e, const Eigen::VectorXd& u_full) const {
  return with_degree(model_->degree(), [&](auto P) -> Eigen::VectorXd {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    ElementRest<N> scratch;
    const ElementRest<N>& rest = rest_->element<p>(*model_, e, scratch, true);
    NodeVector<N> f;
    rest_->material<p>().force(rest, element_positions<N>(*model_, e, rest.X, u_full), f, nullptr);
    return f;
  });
}

Eigen::VectorXd MechanicalSystem::element_damping_force(int e, const Eigen::VectorXd& u_full,
                                                        const Eigen::VectorXd& v_full) const {
  return with_degree(model_->degree(), [&](auto P) -> Eigen::VectorXd {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    NodeVector<N> out = NodeVector<N>::Zero();
    if (!has_damping()) return out;
    const int* nodes = model_->space.nodes(e);
    NodeVector<N> ve;
    for (int i = 0; i < N; ++i) ve.template segment<3>(3 * i) = v_full.segment<3>(3 * nodes[i]);
    if (options_.damping_mass != 0) {
      const ElementData& d = model_->elements[e];
      const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) out.template segment<3>(3 * i) += options_.damping_mass * Me(i, j) * ve.template segment<3>(3 * j);
    }
    if (options_.damping_stiffness != 0) {
      ElementRest<N> scratch;
      const ElementRest<N>& rest = rest_->element<p>(*model_, e, scratch, true);
      NodeMatrix<N> Kd;
      rest_->material<p>().damping_stiffness(rest, element_positions<N>(*model_, e, rest.X, u_full), Kd);
      out.noalias() += options_.damping_stiffness * (Kd * ve);
    }
    return out;
  });
}

std::vector<StressStrain> MechanicalSystem::element_stress_strain(int e, const Eigen::VectorXd& u_full,
                                                                  const std::vector<Eigen::Vector4d>& points) const {
  return with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    ElementRest<N> scratch;
    const ElementRest<N>& rest = rest_->element<p>(*model_, e, scratch, false);
    const NodeVector<N> x = element_positions<N>(*model_, e, rest.X, u_full);
    std::vector<StressStrain> out;
    out.reserve(points.size());
    for (const Eigen::Vector4d& b : points) out.push_back(rest_->material<p>().stress_strain(rest, x, b));
    return out;
  });
}

}  // namespace bbfem
