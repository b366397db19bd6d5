# The skill library (participant handout, thesis Appendix II §3.3.1).
# One entry per skill: its canonical id (used in tree files and JSON), whether
# it is an action or a condition, the names people say (the first is the one
# BTUF shows), a description, and the conditions (ids, "not" for false) it
# needs before it runs and makes true when it succeeds.
# The grammar, the tree pictures and the help text all read this file.
skills:
  - id: FreeArmFromUnderneathTable
    kind: action
    spoken: [free arm, free the arm, free arm from underneath table, free the arm from under the table]
    description: Move the arm out from under the table top into the free space above it.
    achieves: [not ArmBlockedByTable]
  - id: ReachObjectWithArm
    kind: action
    spoken: [reach object, reach the object, reach for the object]
    description: Move the open gripper around the object on the table.
    needs: [not ArmBlockedByTable, ObstacleRemoved]
    achieves: [ObjectReachedWithArm]
  - id: GraspObjectWithGripper
    kind: action
    spoken: [grasp object, grasp the object, grab the object, grab object]
    description: Close the gripper on the object.
    needs: [ObjectReachedWithArm]
    achieves: [ObjectGraspedWithGripper]
  - id: LiftObjectFromTableWithArm
    kind: action
    spoken: [lift object, lift the object]
    description: Lift the grasped object off the table.
    needs: [ObjectGraspedWithGripper]
  - id: InspectObjectWhileLiftedFromTable
    kind: action
    spoken: [inspect object, inspect the object]
    description: Turn the lifted object in view of the camera.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectInspectedWhileLiftedFromTable]
  - id: PlaceObjectOnTable
    kind: action
    spoken: [place object, place the object, place the object on the table, put the object back]
    description: Put the object back where it was taken from and release it.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectPlacedOnTable]
  - id: PlaceObjectFurtherAwayOnTable
    kind: action
    spoken: [place object further away, place the object further away]
    description: Put the object down further away on the table and release it.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectPlacedOnTable]
  - id: RemoveObstacleWithGripper
    kind: action
    spoken: [remove obstacle, remove the obstacle]
    description: Push the obstacle out of the way to the object.
    needs: [not ArmBlockedByTable]
    achieves: [ObstacleRemoved]
  - id: Idler
    kind: action
    spoken: [reset, go to idle]
    description: Return the arm to its idle pose.
  - id: ObstacleRemoved
    kind: condition
    spoken: [obstacle removed, the obstacle is removed, the obstacle removed]
    description: Nothing blocks the path from the arm to the object.
  - id: ObjectReachedWithArm
    kind: condition
    spoken: [object reached, the object is reached, the object reached]
    description: The open gripper is around the object.
  - id: ObjectGraspedWithGripper
    kind: condition
    spoken: [object grasped, the object is grasped, the object grasped]
    description: The object is held between both fingers.
  - id: ObjectInspectedWhileLiftedFromTable
    kind: condition
    spoken: [object inspected, the object is inspected, the object inspected]
    description: The object was inspected while lifted from the table.
  - id: ObjectPlacedOnTable
    kind: condition
    spoken: [object placed, object placed on table, the object is placed on the table, the object placed on the table, the object is placed, the object is back on the table]
    description: The object rests on the table, released, after it was inspected.
  - id: ArmBlockedByTable
    kind: condition
    spoken: [arm blocked by table, the arm is blocked by the table]
    description: The arm is under the table top, where the table blocks it.
