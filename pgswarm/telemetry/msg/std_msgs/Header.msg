# Stamp and coordinate frame of data.
builtin_interfaces/Time stamp
string frame_id
