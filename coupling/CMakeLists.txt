vgdr_module(vgdr_coupling DEPS vgdr_dsp vgdr_rig vgdr_particles)
