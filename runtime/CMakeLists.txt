# runtime/: Eigen only, never GiNaC.
