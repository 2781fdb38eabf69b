"""The task level: the MMDP solved exactly, the DQN trained on it and both compared."""
