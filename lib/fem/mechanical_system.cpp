#include <bbfem/fem/mechanical_system.hpp>

#include <bbfem/fem/degree.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <Eigen/Geometry>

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
  /// The corotational material with another tangent than the configured
  /// one, made when first asked for (index: CorotationTangent).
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
};

namespace {
template <int N>
std::unique_ptr<Material<N>> make_material(const MaterialSpec& material, const CorotationOptions& corotation) {
  if (material.model == MaterialSpec::Model::corotational)
    return std::make_unique<CorotationalMaterial<N>>(corotation);
  return std::make_unique<LinearMaterial<N>>();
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

/// Tangents that clamp the symmetric Hessian, which only the consistent force has.
bool needs_consistent(CorotationTangent t) {
  return t == CorotationTangent::projected || t == CorotationTangent::semidefinite;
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
    : model_(require_model(std::move(shared))), options_(options), f_ext_(std::move(f_ext)),
      rest_(std::make_unique<Rest>()) {
  const Model& model = *model_;
  if (f_ext_.size() != model.num_free())
    throw InputError("MechanicalSystem: the external force has " + std::to_string(f_ext_.size()) +
                     " entries, the model " + std::to_string(model.num_free()) + " free DOFs");
  if (!(options.damping_mass >= 0) || !(options.damping_stiffness >= 0))
    throw InputError("MechanicalSystem: damping coefficients must be >= 0");
  if (needs_consistent(options.tangent) && !is_linear() && model.material.corotation == CorotationForce::paper)
    throw InputError("MechanicalSystem: the projected tangent needs the consistent corotational force");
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
  if (is_linear()) return;  // f = K_rest u: no element-wise data needed
  with_degree(model.degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    auto& rest = rest_->elements<p>();
    rest.resize(model.mesh.num_tets());
    rest_->k0_norm.resize(model.mesh.num_tets());
    for (int e = 0; e < model.mesh.num_tets(); ++e) {
      const ElementData& d = model.elements[e];
      rest[e].K0 = stiffness_matrix<p>(d.geometry, d.lame);
      rest_->k0_norm[e] = rest[e].K0.norm();
      for (int i = 0; i < N; ++i) rest[e].X.template segment<3>(3 * i) = model.space.rest_positions[model.space.nodes(e)[i]];
      rest[e].grad_lambda = d.geometry.grad_lambda;
    }
    if constexpr (p == 1) rest_->material1 = make_material<4>(model.material, corotation()); else rest_->material2 = make_material<10>(model.material, corotation());
  });
}

MechanicalSystem::~MechanicalSystem() = default;

CorotationOptions MechanicalSystem::corotation() const {
  CorotationOptions o;
  o.inversion_threshold = model_->material.inversion_threshold;
  o.force = model_->material.corotation;
  o.tangent = options_.tangent;
  return o;
}

bool MechanicalSystem::symmetric_tangent() const {
  return is_linear() || model_->material.corotation == CorotationForce::consistent;
}

void MechanicalSystem::damping_force(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out.setZero(size());
  if (!has_damping()) return;
  if (!damping_rotates()) {
    for (int c = 0; c < M_.n; ++c)
      for (int k = M_.col_start[c]; k < M_.col_start[c + 1]; ++k) out[M_.row_index[k]] += damping_values_[k] * v[c];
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
  const auto& rest = rest_->elements<P>();
  const Material<N>& material = rest_->material<P>();
  const Eigen::VectorXd u_full = expand_from_free(*model_, u);
  const Eigen::VectorXd v_full = v ? expand_from_free(*model_, *v) : Eigen::VectorXd();
  const double beta = options_.damping_stiffness;
  CscMatrix Dm;
  if (D) {
    take_pattern(model_->pattern, nullptr, Dm);
    for (std::size_t k = 0; k < M_.values.size(); ++k) Dm.values[k] = options_.damping_mass * M_.values[k];
  }
  Timer timer;
  NodeMatrix<N> Kd;
  NodeVector<N> ve, fe;
  for (int e = 0; e < model_->mesh.num_tets(); ++e) {
    const NodeVector<N> x = element_positions<N>(*model_, e, rest[e].X, u_full);
    material.damping_stiffness(rest[e], x, Kd);
    const int* nodes = model_->space.nodes(e);
    if (out) {
      for (int i = 0; i < N; ++i) ve.template segment<3>(3 * i) = v_full.segment<3>(3 * nodes[i]);
      fe.noalias() = beta * (Kd * ve);
      for (int i = 0; i < N; ++i)
        for (int a = 0; a < 3; ++a) {
          const int dof = model_->dofs(nodes[i], a);
          if (dof >= 0) (*out)[dof] += fe[3 * i + a];
        }
    }
    if (D) scatter_add(model_->space, model_->dofs, model_->scatter, e, Kd, beta, Dm);
  }
  if (D) D->swap(Dm.values);
  counters_.seconds_forces += timer.seconds();
}

template <int P>
void MechanicalSystem::evaluate(const Eigen::VectorXd& u, Eigen::VectorXd& f, CscMatrix* K,
                                CorotationTangent tangent) {
  constexpr int N = kN<P>;
  const auto& rest = rest_->elements<P>();
  const Material<N>* chosen = &rest_->material<P>();
  if (K && tangent != options_.tangent) {
    auto& other = rest_->other<P>(tangent);
    if (!other) {
      CorotationOptions o = corotation();
      o.tangent = tangent;
      other = std::make_unique<CorotationalMaterial<N>>(o);
    }
    chosen = other.get();
  }
  const Material<N>& material = *chosen;
  const Eigen::VectorXd u_full = expand_from_free(*model_, u);
  f.setZero(size());
  if (K) take_pattern(model_->pattern, nullptr, *K);
  NodeVector<N> fe;
  NodeMatrix<N> Ke;
  int svd = 0, inverted = 0, singular = 0;
  double t_kernel = 0, t_scatter = 0;
  for (int e = 0; e < model_->mesh.num_tets(); ++e) {
    Timer timer;
    const NodeVector<N> x = element_positions<N>(*model_, e, rest[e].X, u_full);
    const MaterialEvaluation ev = material.force(rest[e], x, fe, K ? &Ke : nullptr);
    t_kernel += timer.seconds();
    timer.reset();
    svd += ev.used_svd;
    inverted += ev.det_F <= 0;
    singular += ev.rotation_singular;
    const int* nodes = model_->space.nodes(e);
    for (int i = 0; i < N; ++i)
      for (int a = 0; a < 3; ++a) {
        const int dof = model_->dofs(nodes[i], a);
        if (dof >= 0) f[dof] += fe[3 * i + a];
      }
    if (K) scatter_add(model_->space, model_->dofs, model_->scatter, e, Ke, 1.0, *K);
    t_scatter += timer.seconds();
  }
  if (!f.allFinite()) throw StateError("internal force is not finite");
  ++counters_.force_evaluations;
  if (K) ++counters_.tangent_evaluations;
  if (material.rotates()) ++counters_.rotation_updates;
  counters_.svd_fallbacks += svd;
  counters_.singular_rotations += singular;
  counters_.last_svd_fallbacks = svd;
  counters_.last_inverted = inverted;
  counters_.seconds_forces += t_kernel;
  counters_.seconds_assembly += t_scatter;
}

void MechanicalSystem::internal_force(const Eigen::VectorXd& u, Eigen::VectorXd& f) {
  if (is_linear()) {
    Timer timer;
    K_rest_.multiply(u, f);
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
  if (needs_consistent(tangent) && model_->material.corotation == CorotationForce::paper)
    throw InputError("MechanicalSystem: the projected and semidefinite tangents need the consistent corotational force");
  with_degree(model_->degree(), [&](auto P) {
    evaluate<decltype(P)::value>(u, f, &K, tangent);
    if (damping_rotates()) evaluate_damping<decltype(P)::value>(u, nullptr, nullptr, &damping_values_);
  });
}

CorotationTangent MechanicalSystem::semidefinite_tangent() const {
  if (options_.tangent != CorotationTangent::exact) return options_.tangent;
  return model_->material.corotation == CorotationForce::consistent ? CorotationTangent::semidefinite
                                                                      : CorotationTangent::warped;
}

double MechanicalSystem::internal_force_scale(const Eigen::VectorXd& u) const {
  if (is_linear()) {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(size());
    for (int c = 0; c < K_rest_.n; ++c)
      for (int k = K_rest_.col_start[c]; k < K_rest_.col_start[c + 1]; ++k)
        s[K_rest_.row_index[k]] += std::abs(K_rest_.values[k] * u[c]);
    return s.norm();
  }
  const Eigen::VectorXd u_full = expand_from_free(*model_, u);
  return with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    const auto& rest = rest_->elements<p>();
    double sum = 0;
    for (int e = 0; e < model_->mesh.num_tets(); ++e) {
      const double m = rest_->k0_norm[e] * element_positions<N>(*model_, e, rest[e].X, u_full).norm();
      sum += m * m;
    }
    return std::sqrt(sum);
  });
}

void MechanicalSystem::effective_matrix(double aM, double aD, double aK, const CscMatrix& K, CscMatrix& A) const {
  if (A.n != M_.n || A.row_index.size() != M_.row_index.size()) A = model_->pattern;
  const bool damped = has_damping() && aD != 0;
  for (std::size_t k = 0; k < A.values.size(); ++k)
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
  Eigen::VectorXd Mv;
  M_.multiply(v, Mv);
  return 0.5 * v.dot(Mv);
}

MechanicalSystem::Momentum MechanicalSystem::momentum(const Eigen::VectorXd& u, const Eigen::VectorXd& v) const {
  const Eigen::VectorXd u_full = expand_from_free(*model_, u), v_full = expand_from_free(*model_, v);
  Momentum m;
  with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    for (int e = 0; e < model_->mesh.num_tets(); ++e) {
      const ElementData& d = model_->elements[e];
      const ScalarElementMatrix<p> Me = mass_matrix<p>(d.geometry, d.density);
      const int* nodes = model_->space.nodes(e);
      for (int j = 0; j < N; ++j) {
        const Eigen::Vector3d vj = v_full.segment<3>(3 * nodes[j]);
        Eigen::Vector3d Mx = Eigen::Vector3d::Zero();  // sum_i M_ij x_i
        for (int i = 0; i < N; ++i)
          Mx += Me(i, j) * (model_->space.rest_positions[nodes[i]] + u_full.segment<3>(3 * nodes[i]));
        m.linear += Me.col(j).sum() * vj;
        m.angular += Mx.cross(vj);
      }
    }
  });
  return m;
}

double MechanicalSystem::elastic_energy(const Eigen::VectorXd& u) const {
  if (is_linear()) {
    Eigen::VectorXd Ku;
    K_rest_.multiply(u, Ku);
    return 0.5 * u.dot(Ku);
  }
  const Eigen::VectorXd u_full = expand_from_free(*model_, u);
  return with_degree(model_->degree(), [&](auto P) {
    constexpr int p = decltype(P)::value;
    constexpr int N = kN<p>;
    const auto& rest = rest_->elements<p>();
    double energy = 0;
    for (int e = 0; e < model_->mesh.num_tets(); ++e)
      energy += rest_->material<p>().energy(rest[e], element_positions<N>(*model_, e, rest[e].X, u_full));
    return energy;
  });
}

std::vector<double> MechanicalSystem::det_F(const Eigen::VectorXd& u) const {
  const Eigen::VectorXd u_full = expand_from_free(*model_, u);
  std::vector<double> out(model_->mesh.num_tets());
  for (int e = 0; e < model_->mesh.num_tets(); ++e)
    out[e] = corner_deformation_gradient(*model_, e, u_full).determinant();
  return out;
}

}  // namespace bbfem
