"""Sequences of stacks: candidate switches, the control-law break test, segmentation, the
streaming recognizer and transitions between stacks."""
