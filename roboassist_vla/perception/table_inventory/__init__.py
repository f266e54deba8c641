"""The table inventory from camera frames: RGB-D renders -> blobs above the table tops -> classes and
positions (OpenCV, numpy; no MuJoCo object poses are read), and the object memory M_t over it."""
