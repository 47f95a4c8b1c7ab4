set terminal pngcairo size 1760,580 enhanced font 'Sans,12'
set output "regimes.png"
set title "hopper regimes: the paper's Table 4 and vgdr (majority of 3 seeds)" noenhanced
set label 1 "left half: the paper (Faqih et al. 2006, Table 4); right half: vgdr (majority, seeds with it); whole cell: vgdr, no paper entry" at graph 0.5, graph 1 center offset 0,1 noenhanced font 'Sans,10'
set title offset 0,1.5
set xlabel "cone wall angle from the horizontal [deg] / orifice [in.]" noenhanced
set xrange [0:15]
set yrange [0:4]
unset border
set tmargin 5
set bmargin 6
set xtics ("35°/0.5" 0.5, "35°/0.75" 1.5, "35°/1" 2.5, "45°/0.5" 3.5, "45°/0.75" 4.5, "45°/1" 5.5, "55°/0.5" 6.5, "55°/0.75" 7.5, "55°/1" 8.5, "65°/0.5" 9.5, "65°/0.75" 10.5, "65°/1" 11.5, "75°/0.5" 12.5, "75°/0.75" 13.5, "75°/1" 14.5) scale 0 noenhanced
set ytics ("fast_flo_lactose" 3.5, "avicel_ph102" 2.5, "avicel_ph101" 1.5, "regular_lactose" 0.5) scale 0 noenhanced
set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 reverse Left width -4 noenhanced samplen 1.5 font 'Sans,11'
plot "regimes.dat" index 0 using 1:2:3:4:5:6:7 with boxxyerror fillstyle solid 1.0 noborder lc rgb variable notitle, \
     "regimes.dat" index 1 using 1:2:3:4 with labels tc rgb variable font 'Sans Bold,15' noenhanced notitle, \
     "regimes.dat" index 2 using 1:2:3:4 with labels tc rgb variable font 'Sans,10' noenhanced notitle, \
     NaN with boxes fillstyle solid 1.0 noborder lc rgb "#0072B2" title "MF mass flow", \
     NaN with boxes fillstyle solid 1.0 noborder lc rgb "#009E73" title "FF funnel flow", \
     NaN with boxes fillstyle solid 1.0 noborder lc rgb "#F0E442" title "IF intermittent", \
     NaN with boxes fillstyle solid 1.0 noborder lc rgb "#D55E00" title "NF no flow", \
     NaN with boxes fillstyle solid 1.0 noborder lc rgb "#999999" title "ERR every run failed"
