# Volumetric flow rate through one measurement section of the simulated plant.
#
# header.stamp: simulated time of the measurement (the same clock as /clock).
# header.frame_id: the name of the measurement section in the scene (e.g. "discharge").

std_msgs/Header header

# m^3/s, volumetric, positive in the section's normal direction.
float64 flow_rate
