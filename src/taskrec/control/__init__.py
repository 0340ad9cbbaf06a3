"""The forward side: the strict stack-of-tasks controller, scheduled stacks, the kinematic
simulator, stack files and the stack files shipped with taskrec."""
