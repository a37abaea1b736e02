// Closed forms and precise numerical solutions of beam theory for a
// cantilever (clamped at x = 0, free at x = L): the references the 3-D
// solid is checked against in the tests and the accuracy study.
//
// - Linear static tip deflection under a tip force P: Euler-Bernoulli
//   delta = P L^3 / (3 E I), and Timoshenko's shear term P L / (kappa G A)
//   added (S. P. Timoshenko and J. M. Gere, Mechanics of Materials, and
//   e.g. Timoshenko & Goodier, Theory of Elasticity, 3rd ed., section 21).
//   kappa for a rectangle: G. R. Cowper, "The shear coefficient in
//   Timoshenko's beam theory", J. Appl. Mech. 33 (1966) 335-340:
//   kappa = 10 (1 + nu) / (12 + 11 nu).
// - Bending frequencies: Euler-Bernoulli omega_n = (beta_n L)^2
//   sqrt(E I / (rho A L^4)) with beta_n L the n-th root of
//   cos x cosh x = -1 (1.87510407, 4.69409113, 7.85475744, then about
//   (2n - 1) pi / 2; e.g. Blevins, Formulas for Natural Frequency and Mode
//   Shape, table 8-1), and Timoshenko's (shear and rotary inertia) from his
//   two equations, solved here by shooting (see the .cpp).
// - The elastica: the inextensible Euler-Bernoulli cantilever under a
//   large dead tip load, K. E. Bisshopp and D. C. Drucker, "Large
//   deflection of cantilever beams", Quart. Appl. Math. 3 (1945) 272-275,
//   solved by shooting (see the .cpp) and checked against K. Mattiasson,
//   Int. J. Numer. Meth. Eng. 17 (1981) 145-153, Table I, in the tests.
#pragma once

namespace bbfem {

/// Cowper's shear coefficient of a rectangular section.
double cowper_shear_coefficient_rectangle(double poisson);

/// A uniform prismatic cantilever. shear_modulus G, section area A and
/// second moment I about the bending axis.
struct BeamSection {
  double length = 1, young = 1, shear_modulus = 0.5, density = 1;
  double area = 1, inertia = 1, shear_coefficient = 5.0 / 6.0;
};

/// A rectangular b x t section (bending in the direction of t) of an
/// isotropic material, with Cowper's kappa.
BeamSection rectangular_beam(double length, double width, double thickness, double young, double poisson,
                             double density);

/// Linear tip deflection under the tip force P: Euler-Bernoulli, and with
/// Timoshenko's shear term.
double euler_bernoulli_tip_deflection(const BeamSection& beam, double force);
double timoshenko_tip_deflection(const BeamSection& beam, double force);

/// First bending angular frequency omega (rad/s): Euler-Bernoulli, and
/// Timoshenko (shear and rotary inertia).
double euler_bernoulli_first_omega(const BeamSection& beam);
double timoshenko_first_omega(const BeamSection& beam);

/// The n-th (n >= 1) bending angular frequency of the cantilever (rad/s):
/// Euler-Bernoulli, and Timoshenko (the n-th root of his frequency
/// equation, which for a beam of this library's slenderness lies below
/// the second spectrum). Throws InputError for n < 1.
double euler_bernoulli_omega(const BeamSection& beam, int n);
double timoshenko_omega(const BeamSection& beam, int n);

/// Tip displacements of the elastica over L: down (in the load's
/// direction) and the shortening along the beam.
struct ElasticaTip {
  double vertical = 0, shortening = 0;
};

/// The elastica at the load parameter k = P L^2 / (E I) > 0.
ElasticaTip elastica_tip(double k);

}  // namespace bbfem
