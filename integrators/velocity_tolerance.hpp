// The default velocity tolerance of IDA and ARKODE (atol_velocity), from
// the displacement tolerance atol and the mesh.
//
// The error test of both integrators weighs every component of y = [u; v]
// by its absolute tolerance. In a mode of angular frequency w the errors
// of u and v go together, e_v ~ w e_u, so the velocity test
// e_v / atol_velocity is as strict as the displacement test e_u / atol at
// w = atol_velocity / atol, looser below and stricter above. One scalar
// tolerance (atol_velocity = atol: w = 1 rad/s) makes the velocity test the
// strict one for every elastic mode, so the velocities of the mesh modes a
// sudden load excites (amplitude about g / w) set the step: the integrators
// resolve vibrations the mesh does not carry accurately, at tens of
// thousands of steps, and the error no longer follows rtol.
//
// The default puts the crossover at the frequency of a wave whose length
// is 2 pi element sizes (about six elements, where a quadratic mesh stops
// resolving waves):
//   atol_velocity = atol * w_mesh,   w_mesh = c / h,
// c the largest P-wave speed sqrt((lambda + 2 mu) / rho) of the model's
// elements and h the edge of the regular tetrahedron of the mean element
// volume, h = (6 sqrt(2) V_mean)^(1/3). The modes the mesh resolves are
// then controlled through their displacements, and a mode above w_mesh is
// left alone once its velocity is below atol_velocity. Measured on a
// jittered P2 cantilever (README, "Tolerances"): the steps are as few as
// with any larger crossover (they stop falling near c / h), and the tip
// error falls with rtol; the largest element frequency instead (an upper
// bound of the mesh's frequencies, 40-60 c / h there) left the velocities
// so loose that ARKODE at rtol 1e-3 gained energy in Newton iterations
// converged only to that tolerance.
#pragma once

#include <bbfem/fem/model.hpp>

namespace bbfem {

/// w_mesh = c / h of the file comment [rad/s].
double mesh_wave_frequency(const Model& model);

/// atol * mesh_wave_frequency(model): the velocity tolerance [m/s] IDA and
/// ARKODE use when atol_velocity is 0 (see the file comment).
double default_atol_velocity(const Model& model, double atol);

}  // namespace bbfem
