"""Human motion: hand movements in motion capture, their minimum-jerk analysis, and imitation by a
robot."""
