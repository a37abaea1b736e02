#include <bbfem/util/parallel.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bbfem {

bool openmp_enabled() {
#ifdef _OPENMP
  return true;
#else
  return false;
#endif
}

int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

void set_max_threads([[maybe_unused]] int n) {
#ifdef _OPENMP
  if (n >= 1) omp_set_num_threads(n);
#endif
}

}  // namespace bbfem
