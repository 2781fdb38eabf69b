# The paper's task planner: a DQN over joint actions (three hidden layers of 16).
horizon: 60
