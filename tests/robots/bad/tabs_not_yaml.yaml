format: cdpr-robot/1
platform:
	mass: 0.08
