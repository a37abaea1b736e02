# timer.hpp is header-only.
target_sources(bbfem PRIVATE parallel.cpp)
