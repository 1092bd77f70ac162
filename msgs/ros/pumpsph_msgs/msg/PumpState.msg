# Aggregated state of the simulated pump plant, published once per control period.
#
# All values are SI. Pressures are gauge pressures: relative to the scene's reference
# pressure (the pressure at which the weakly compressible fluid has its rest density),
# not absolute. Rotation quantities are signed about the shaft axis defined in the scene
# (right-hand rule); speeds are in revolutions per minute, the unit pump engineers use.
# A quantity the scene does not define (e.g. no suction section) is NaN.

# Health levels (see health and health_message below).
# Solver stable, all measurements valid.
uint8 HEALTH_OK=0
# Running, but results are suspect (e.g. particles lost, time step limited, command rejected).
uint8 HEALTH_DEGRADED=1
# The solver failed (e.g. blow-up); the values are the last valid ones and no more will follow.
uint8 HEALTH_FAILED=2
# The plant is stopped (by request, end of run, or a watchdog action).
uint8 HEALTH_STOPPED=3

# header.stamp: simulated time of this state; header.frame_id: the shaft frame of the scene.
std_msgs/Header header

float64 suction_pressure      # Pa, gauge (relative to the scene's reference pressure), mean over the suction section
float64 discharge_pressure    # Pa, gauge (relative to the scene's reference pressure), mean over the discharge section
float64 flow_rate             # m^3/s, volumetric, through the discharge section, positive in its normal direction
float64 shaft_torque          # N m, torque of the fluid on the impeller about the shaft axis (negative when pumping)
float64 shaft_speed_rpm       # rpm, measured (applied) shaft speed about the shaft axis
float64 commanded_speed_rpm   # rpm, speed target in force (after validation and clamping, before the slew-rate limit)
float64 head                  # m, H = [p/(rho g) + V^2/(2 g) + z]_discharge - [...]_suction, g = 9.81 m/s^2 by definition
float64 hydraulic_power       # W, rho g Q H
float64 shaft_power           # W, power the shaft delivers to the fluid: -shaft_torque * omega
float64 efficiency            # -, hydraulic_power / shaft_power (NaN when shaft_power <= 0)
float64 euler_shaft_power     # W, shaft power from Euler's turbomachine equation (omega times the angular momentum flux)

uint64 step                   # solver steps taken since the start of the run
float64 dt                    # s, current solver time step
uint32 particle_count         # fluid particles in the domain
uint32 particles_lost         # fluid particles removed since the start (left the domain or became invalid)

uint8 health                  # one of the HEALTH_* constants above
string health_message         # human-readable reason for the current health level (empty when OK)
