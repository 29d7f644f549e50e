"""Device drivers for the boat's Pi: each talks to one device file through a well-kept library."""
