"""The beating heart as it is really seen (issue 25; docs/environment.md): the true motion a
tracker is scored against, a modality's frames of it, the sphere fitted to a frame, the cardiac
phase from the ECG, the heart tracker, the run of a tracker against the truth, and the
registration and stamp calibrations. Numpy only: the LCM peers are in dvf_rt.peers."""
