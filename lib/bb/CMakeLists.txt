target_sources(bbfem PRIVATE bb_space.cpp bernstein.cpp)
