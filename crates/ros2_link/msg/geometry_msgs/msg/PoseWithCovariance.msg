Pose pose
# Row-major 6x6 covariance (x, y, z, rotation about X, Y, Z).
float64[36] covariance
