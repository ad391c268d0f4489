# Stamp and coordinate frame of a message.
builtin_interfaces/Time stamp
string frame_id
