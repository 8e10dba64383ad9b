# One vertex of an instruction graph: do `action(args)`, then go to vertex `next`.
# action: SetReconfiguring | Enable | Disable | SetSpeed | MoveAbsH | Deadline | End, or the CP3
# names SetSensor | StartNodes | KillNodes; args as text (numbers in decimal).
# MoveAbsH args: x, y, speed, heading[, waypoint name]. next: 0 for End.
uint32 id
string action
string[] args
uint32 next
