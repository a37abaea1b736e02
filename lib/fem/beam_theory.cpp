#include <bbfem/fem/beam_theory.hpp>

#include <bbfem/util/error.hpp>

#include <array>
#include <cmath>
#include <string>

namespace bbfem {

double cowper_shear_coefficient_rectangle(double poisson) { return 10 * (1 + poisson) / (12 + 11 * poisson); }

BeamSection rectangular_beam(double length, double width, double thickness, double young, double poisson,
                             double density) {
  BeamSection b;
  b.length = length;
  b.young = young;
  b.shear_modulus = young / (2 * (1 + poisson));
  b.density = density;
  b.area = width * thickness;
  b.inertia = width * thickness * thickness * thickness / 12;
  b.shear_coefficient = cowper_shear_coefficient_rectangle(poisson);
  return b;
}

double euler_bernoulli_tip_deflection(const BeamSection& b, double force) {
  return force * b.length * b.length * b.length / (3 * b.young * b.inertia);
}

double timoshenko_tip_deflection(const BeamSection& b, double force) {
  return euler_bernoulli_tip_deflection(b, force) + force * b.length / (b.shear_coefficient * b.shear_modulus * b.area);
}

namespace {

/// The n-th positive root of cos x cosh x + 1 = 0, by Newton from 1.875
/// (n = 1) or (2n - 1) pi / 2 (n >= 2, where cosh x makes the root
/// approach that zero of cos x: 4.694 against 4.712 for n = 2).
double cantilever_root(int n) {
  double x = n == 1 ? 1.875 : (2 * n - 1) * 1.5707963267948966;
  for (int i = 0; i < 50; ++i) {
    const double f = std::cos(x) * std::cosh(x) + 1;
    const double df = -std::sin(x) * std::cosh(x) + std::cos(x) * std::sinh(x);
    const double dx = f / df;
    x -= dx;
    if (std::abs(dx) < 1e-15) break;
  }
  return x;
}

/// Timoshenko's free vibration at omega, w the deflection and psi the
/// section rotation (Timoshenko 1921; e.g. Han, Benaroya and Wei, J. Sound
/// Vib. 225 (1999) 935-988, eqs. 69-70):
///   kappa G A (w'' - psi') + rho A omega^2 w = 0,
///   E I psi'' + kappa G A (w' - psi) + rho I omega^2 psi = 0.
/// Clamped at 0 (w = psi = 0), the two solutions started with w'(0) = 1 and
/// psi'(0) = 1 (RK4, 4000 steps) are combined to meet the free end's
/// conditions E I psi'(L) = 0 (moment) and kappa G A (w'(L) - psi(L)) = 0
/// (shear); omega is a frequency when that 2 x 2 system is singular: its
/// determinant is returned.
double free_end_determinant(const BeamSection& b, double omega) {
  using Y = std::array<double, 4>;  // w, w', psi, psi'
  const double kGA = b.shear_coefficient * b.shear_modulus * b.area, EI = b.young * b.inertia;
  const double mA = b.density * b.area * omega * omega, mI = b.density * b.inertia * omega * omega;
  const auto rate = [&](const Y& y) {
    return Y{y[1], y[3] - mA * y[0] / kGA, y[3], -(kGA * (y[1] - y[2]) + mI * y[2]) / EI};
  };
  const auto shoot = [&](Y y) {
    const int n = 4000;
    const double h = b.length / n;
    for (int i = 0; i < n; ++i) {
      Y k1 = rate(y), t;
      for (int c = 0; c < 4; ++c) t[c] = y[c] + h / 2 * k1[c];
      Y k2 = rate(t);
      for (int c = 0; c < 4; ++c) t[c] = y[c] + h / 2 * k2[c];
      Y k3 = rate(t);
      for (int c = 0; c < 4; ++c) t[c] = y[c] + h * k3[c];
      Y k4 = rate(t);
      for (int c = 0; c < 4; ++c) y[c] += h / 6 * (k1[c] + 2 * k2[c] + 2 * k3[c] + k4[c]);
    }
    return y;
  };
  const Y a = shoot({0, 1, 0, 0}), c = shoot({0, 0, 0, 1 / b.length});
  return a[3] * (c[1] - c[2]) - c[3] * (a[1] - a[2]);
}

}  // namespace

double euler_bernoulli_omega(const BeamSection& b, int n) {
  if (n < 1) throw InputError("euler_bernoulli_omega: the mode number must be >= 1");
  const double x = cantilever_root(n);
  return x * x * std::sqrt(b.young * b.inertia / (b.density * b.area)) / (b.length * b.length);
}

double timoshenko_omega(const BeamSection& b, int n) {
  if (n < 1) throw InputError("timoshenko_omega: the mode number must be >= 1");
  // Shear and rotary inertia only lower each frequency: the n-th sign
  // change of the determinant, scanned up from 0.2 omega_EB,1 to 1.01
  // omega_EB,n, then bisection. The scan takes steps of 0.002025 omega_EB,1
  // up to 1.01 omega_EB,1 and of 0.01 omega_EB,1 beyond (the bending roots
  // are more than 2 omega_EB,1 apart). For very slender beams the
  // determinant's root carries noise of order 1e-8 in omega, so the bracket
  // (these steps) decides those digits.
  const double eb_1 = euler_bernoulli_omega(b, 1), eb_n = euler_bernoulli_omega(b, n);
  double lo = 0.2 * eb_1, f_lo = free_end_determinant(b, lo);
  int roots = 0;
  for (int i = 1; lo < 1.01 * eb_n; ++i) {
    double hi = i <= 400 ? eb_1 * (0.2 + 0.81 * i / 400) : eb_1 * (1.01 + 0.01 * (i - 400));
    const double f_hi = free_end_determinant(b, hi);
    if ((f_lo < 0) != (f_hi < 0) && ++roots == n) {
      for (int it = 0; it < 100 && hi - lo > 1e-14 * hi; ++it) {
        const double mid = 0.5 * (lo + hi), f_mid = free_end_determinant(b, mid);
        if ((f_mid < 0) == (f_lo < 0)) lo = mid, f_lo = f_mid;
        else hi = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = hi, f_lo = f_hi;
  }
  throw SolverError("timoshenko_omega: no frequency " + std::to_string(n) +
                    " found below 1.01 times Euler-Bernoulli's");
}

double euler_bernoulli_first_omega(const BeamSection& b) { return euler_bernoulli_omega(b, 1); }

double timoshenko_first_omega(const BeamSection& b) { return timoshenko_omega(b, 1); }

namespace {

/// theta'(1) of the elastica theta'' = -k cos(theta), theta(0) = 0, shot
/// with theta'(0) = w0 (RK4, n steps over s in [0, 1]), and the tip
/// displacements of that trajectory. From the moment balance E I theta'(s)
/// = P (x(L) - x(s)) differentiated once (Bisshopp and Drucker 1945); the
/// free end needs theta'(1) = 0; v = int sin(theta) ds, u = 1 - int
/// cos(theta) ds.
double shoot_elastica(double k, double w0, int n, ElasticaTip& tip) {
  struct S { double theta, w, x, z; };
  const auto rate = [k](const S& s) { return S{s.w, -k * std::cos(s.theta), std::cos(s.theta), std::sin(s.theta)}; };
  const auto add = [](const S& s, double h, const S& d) {
    return S{s.theta + h * d.theta, s.w + h * d.w, s.x + h * d.x, s.z + h * d.z};
  };
  S s{0, w0, 0, 0};
  const double h = 1.0 / n;
  for (int i = 0; i < n; ++i) {
    const S k1 = rate(s), k2 = rate(add(s, h / 2, k1)), k3 = rate(add(s, h / 2, k2)), k4 = rate(add(s, h, k3));
    s.theta += h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta);
    s.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
    s.x += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
    s.z += h / 6 * (k1.z + 2 * k2.z + 2 * k3.z + k4.z);
  }
  tip = {s.z, 1 - s.x};
  return s.w;
}

}  // namespace

ElasticaTip elastica_tip(double k) {
  if (!(k > 0)) throw InputError("elastica_tip: k must be > 0");
  // theta'(1) grows with theta'(0) and changes sign in [0, k]
  // (theta'(1) = -k int cos < 0 at 0, and k (1 - int cos) >= 0 at k), so
  // bisection finds the root.
  double lo = 0, hi = k;
  ElasticaTip tip;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (shoot_elastica(k, mid, 1000, tip) < 0 ? lo : hi) = mid;
  }
  shoot_elastica(k, 0.5 * (lo + hi), 1000, tip);
  return tip;
}

}  // namespace bbfem
