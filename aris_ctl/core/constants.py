"""Physical constants and the axis names, one definition each.

>>> round(MICRO_G, 11)  # 1 ug in m/s^2
9.80665e-06
"""

import math

G0 = 9.80665            # standard gravity, m/s^2 (CGPM 1901; 1 ug = 9.80665e-6 m/s^2)
MICRO_G = 1e-6 * G0     # m/s^2 per ug: multiply a level in ug by it to get SI
TWO_PI = 2.0 * math.pi  # rad/s per Hz
AXES = ("x", "y", "z")  # the translational (and rotational) axes, in this order
