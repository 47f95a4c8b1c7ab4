vgdr_module(vgdr_rig DEPS SUNDIALS::cvode Eigen3::Eigen)
