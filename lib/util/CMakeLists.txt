# header-only: timer.hpp
