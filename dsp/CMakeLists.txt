vgdr_module(vgdr_dsp DEPS PkgConfig::FFTW3 Eigen3::Eigen)
