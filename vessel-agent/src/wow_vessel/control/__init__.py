"""Control: MPC at 10 Hz on OSQP, with X-drive allocation."""
