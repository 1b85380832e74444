# The latency sweeps of the shipped robustness suite, the three delay_compensation modes on one
# plot per formation (median final err_p over seeds 1-5, bars min-max). Run from the repository
# after `./bpe suite suites/robustness.yaml`:
#   gnuplot docs/figures/latency-sweep.gp
set terminal svg size 760,420 font 'Helvetica,12' background rgb 'white'
dir = 'out/suite-robustness/plots/'
do for [f in "paper-closed-loop ring10-bpe"] {
  set output 'docs/figures/latency-sweep-'.f.'.svg'
  set title 'neighbour latency on every link, '.f.' (16 s, seeds 1-5)' noenhanced
  set xlabel 'neighbour latency (s)'
  set ylabel 'final err_p (m)' noenhanced
  set logscale y
  set key top left
  set xrange [-0.005:0.105]
  plot dir.'latency-sweep-replay__'.f.'__sweep.dat' u 1:2:3:4 w yerrorlines lw 2 t 'replay (default)', \
       dir.'latency-sweep-predict__'.f.'__sweep.dat' u ($1+0.002):2:3:4 w yerrorlines lw 2 t 'predict', \
       dir.'latency-sweep-none__'.f.'__sweep.dat' u ($1+0.004):2:3:4 w yerrorlines lw 2 t 'none'
}
