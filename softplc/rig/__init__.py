"""Rigs on digital I/O: PWM output modules and cylinders on solenoid valves (seed 001)."""
