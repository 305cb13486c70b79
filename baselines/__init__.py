"""Classical controllers for SupercavDepth-v0 (the paper's sign-switching PID law and its
companions), all with the stable-baselines3 ``predict`` contract. Being built: see the
baselines issue."""
