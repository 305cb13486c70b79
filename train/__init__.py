"""Training and benchmarking of controllers on SupercavDepth-v0 (``python -m train``).
Being built: see the training issue."""
