# This represents force in free space, separated into its linear and angular parts.

Vector3  force
Vector3  torque
