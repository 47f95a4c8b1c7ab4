vgdr_module(vgdr_particles DEPS Eigen3::Eigen vgdr_bullet OpenMP::OpenMP_CXX)
