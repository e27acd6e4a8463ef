campaign: x
tasks:
	t: {stage: noop}
