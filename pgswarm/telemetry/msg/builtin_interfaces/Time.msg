# Time in seconds and nanoseconds since an epoch (here: the start of the simulated run).
int32 sec
uint32 nanosec
