"""PyBullet world, IK, RRT-Connect (OMPL), trajectory optimisation, action instantiation."""
