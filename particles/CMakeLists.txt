vgdr_module(vgdr_particles DEPS Eigen3::Eigen vgdr_bullet OpenMP::OpenMP_CXX)
# sqrt/fmin etc. never need to set errno here: lets GCC inline sqrtsd without the libm fallback
# branch in the contact loops. Results are unchanged (IEEE sqrt is exactly rounded either way).
target_compile_options(vgdr_particles PRIVATE -fno-math-errno)
# The batched contact law must round like contact_force, which is compiled without contraction
# anyway (x86-64's baseline has no FMA); the AVX2 / AVX-512 clones of the batch would otherwise fuse.
# GCC's jump threading splits the batch loop's selects back into branches, which stops the loop from
# vectorising ("control flow in loop", -fopt-info-vec); without it every clone vectorises.
set_source_files_properties(contact_batch.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;$<$<CXX_COMPILER_ID:GNU>:-fno-thread-jumps>")
