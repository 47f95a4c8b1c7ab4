# Coupling-interval convergence of the load-cell record, log-log: RMS and largest difference of
# load_true_N against the reference coupled every DEM step (20 us), a first-order reference line
# through the 1 ms RMS point, and the sensitivity floor (the reference interval with 1000 x tighter
# rig integrator tolerances: a difference that is no coupling error). Data: convergence.dat, written
# by the gtest CoSimulation.CouplingIntervalStudyConvergesToTheIntegratorFloor (see
# docs/coupling.md for the command). Run in this folder: gnuplot convergence.gp
set terminal pngcairo size 960,640 enhanced font 'Sans,12'
set output 'convergence.png'
stats 'convergence.dat' index 0 using (abs($1 - 1e-3) < 1e-12 ? $2 : NaN) name 'A' nooutput
stats 'convergence.dat' index 1 using 2 name 'F' nooutput
e1 = A_max
floor = F_max
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set xrange [5e-5:1e-2]
set yrange [2e-5:3e-2]
set grid xtics ytics mxtics mytics lc rgb '#dddddd'
set key top left box opaque
set title 'Load-cell record vs coupling interval (0.15 s, rotating cohesive bed, 15 rpm)'
set xlabel 'coupling interval {/Symbol D}t_c [s]'
set ylabel 'load-cell force difference vs {/Symbol D}t_c = 2{/Symbol \264}10^{-5} s [N]'
set arrow from 5e-4, graph 0 to 5e-4, graph 1 nohead dt 3 lc rgb '#888888'
set label 'default 0.5 ms' at 5.5e-4, 3e-5 tc rgb '#555555'
plot 'convergence.dat' index 0 using 1:2 with linespoints lw 2 pt 7 ps 1.3 lc rgb '#1f77b4' title 'RMS difference', \
     '' index 0 using 1:3 with linespoints lw 2 pt 5 ps 1.1 lc rgb '#ff7f0e' title 'largest difference', \
     e1 * x / 1e-3 with lines dt 2 lw 2 lc rgb '#000000' title 'first order ({/Symbol \265} {/Symbol D}t_c)', \
     floor with lines dt 4 lw 2 lc rgb '#2ca02c' title 'sensitivity floor (RMS, rig tolerances {/Symbol \264}10^{-3})'
