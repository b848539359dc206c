# Position targets for a group of joints (e.g. 'arm' [rad], 'camera' [pan, tilt] rad).
string name
float32[] cmd
