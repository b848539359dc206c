# One joint's command (e.g. 'gripper': PWM, positive opens, negative closes).
string name
float32 cmd
