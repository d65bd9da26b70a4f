"""Time parameterisation of joint paths with TOPPRA and Ruckig, and limit verification."""
