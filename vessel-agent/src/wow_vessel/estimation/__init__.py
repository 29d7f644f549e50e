"""State estimation: a multi-rate EKF of x = [x, y, ψ, u, v, r] plus IMU biases."""
