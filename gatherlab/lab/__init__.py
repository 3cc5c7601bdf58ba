"""``gatherlab lab``: the interactive lab in the browser (:mod:`gatherlab.lab.app`)."""
