"""The motion engine: formations, transitions, collision-free trajectories and feasibility validation.

Pure and free of I/O: arrays in, arrays and reports out.
"""
