// The polynomial degrees the element kernels are compiled for, and the one
// dispatch from a run-time degree to a compile-time one.
#pragma once

#include <bbfem/util/error.hpp>

#include <string>
#include <type_traits>

namespace bbfem {

/// Whether elements of this degree can be built (P1 and P2 BB elements).
constexpr bool supported_degree(int degree) { return degree == 1 || degree == 2; }

/// Calls f(std::integral_constant<int, P>{}) with P = degree. Throws
/// InputError for a degree other than 1 or 2.
template <typename F>
decltype(auto) with_degree(int degree, F&& f) {
  if (degree == 1) return f(std::integral_constant<int, 1>{});
  if (degree == 2) return f(std::integral_constant<int, 2>{});
  throw InputError("degree " + std::to_string(degree) + ": expected 1 or 2");
}

}  // namespace bbfem
