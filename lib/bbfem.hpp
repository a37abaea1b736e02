// The core of bbfem in one include: BB algebra, tet meshes and their files,
// the model and its mechanical system, linear solvers, the static solve,
// probes and VTU output, and the materials (targets bbfem::bbfem and
// bbfem::materials, what find_package(bbfem) gives). Internals (details/)
// are not here.
//
// The other parts have their own headers and components, so that a program
// that does not use them needs neither their headers nor their dependencies:
//   time integrators (SUNDIALS)  <bbfem/integrators/...>, bbfem::integrators,
//                                find_package(bbfem COMPONENTS integrators)
//   surface meshing (CGAL)       <bbfem/meshing/surface_mesher.hpp>,
//                                bbfem::meshing, COMPONENTS meshing
//   JSON scene files             <bbfem/scene/scene.hpp>, bbfem::scene,
//                                COMPONENTS scene
#pragma once

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/bb/bernstein.hpp>
#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/degree.hpp>
#include <bbfem/fem/dof_map.hpp>
#include <bbfem/fem/element.hpp>
#include <bbfem/fem/material_regions.hpp>
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/modal_analysis.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/model_spec.hpp>
#include <bbfem/fem/parallel_assembly.hpp>
#include <bbfem/fem/prescribed_motion.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/reactions.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/fem/stress.hpp>
#include <bbfem/fem/time_function.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/io/checkpoint.hpp>
#include <bbfem/io/vtu_writer.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/newton.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>
#include <bbfem/materials/corotation.hpp>
#include <bbfem/materials/element_quadrature.hpp>
#include <bbfem/materials/material.hpp>
#include <bbfem/materials/neo_hookean.hpp>
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/mesh_quality.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/mesh/veg_file.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/fnv1a.hpp>
#include <bbfem/util/parallel.hpp>
#include <bbfem/util/timer.hpp>
