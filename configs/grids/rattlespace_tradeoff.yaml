# aris-ctl sweep CONFIG --grid configs/grids/rattlespace_tradeoff.yaml -o DIR
# How much isolation does each extra millimetre of rattlespace buy: the relative-position
# weight against the acceleration weight (h2 designs). 5 x 4 = 20 points.
methods: [h2]
grid:
  design.performance.rattlespace.weight.gain: [1.0, 3.0, 10.0, 30.0, 100.0]
  design.performance.acceleration.weight.gain: [1.0e+4, 3.0e+4, 1.0e+5, 3.0e+5]
