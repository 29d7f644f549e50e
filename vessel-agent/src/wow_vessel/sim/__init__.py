"""Software-in-the-loop: hull physics, environment and sensors. Ground truth lives here and only here."""
