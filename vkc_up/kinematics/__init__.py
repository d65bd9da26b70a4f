"""URDF kinematic trees, SE(3) helpers, chain inversion (Eq. 1), VKC build / attach / detach, URDF export.

numpy only: nothing in this package imports PyBullet.
"""
