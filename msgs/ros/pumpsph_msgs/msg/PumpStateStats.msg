# The companion of PumpState: what the solver steps of one publish period (one control period
# in lockstep) did between two samples, as a data-acquisition system reports a channel's
# mean, spread and extremes beside its anti-aliased sample. Published with every PumpState,
# under the same stamp. Whatever the node's [plant] sampling, these statistics cover every
# step of the period; PumpState holds their mean ("mean" sampling, the default) or the last
# step's value ("instantaneous").
#
# Head and shaft power are computed per step from that step's pressures, velocities, flow and
# torque; the PumpState head is computed from the period's mean readings, so the two means can
# differ by the covariance of the readings over the period.

# header.stamp: simulated time at the end of the period (the PumpState's stamp).
# header.frame_id: the shaft frame of the scene (as PumpState).
std_msgs/Header header

float64 period                         # s, simulated time the period covers
uint32 steps                           # solver steps in the period (0 for the sample at t = 0)

PeriodStatistics suction_pressure      # Pa, gauge, mean over the suction section
PeriodStatistics discharge_pressure    # Pa, gauge, mean over the discharge section
PeriodStatistics flow_rate             # m^3/s through the discharge section
PeriodStatistics shaft_torque          # N m, fluid on the impeller about the shaft axis
PeriodStatistics head                  # m
PeriodStatistics shaft_power           # W

# Wall clock. These two vary from run to run (every other field of a lockstep recording is
# reproduced byte for byte by the same command sequence).
float64 wall_time                      # s, wall-clock time the period took
float64 real_time_factor               # -, simulated s per wall s over the period (period / wall_time)
