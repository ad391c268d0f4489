# A point in time: seconds and nanoseconds since the epoch.
int32 sec
uint32 nanosec
