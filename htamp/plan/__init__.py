"""Task planning: the exact task MMDP, its enumeration, value iteration and policy evaluation."""
