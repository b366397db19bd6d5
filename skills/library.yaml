# The skill library (participant handout, thesis Appendix II §3.3.1).
# One entry per skill: its canonical id (used in tree files and JSON), whether
# it is an action or a condition, the names people say (the first is the one
# BTUF shows), a description, and the conditions (ids, "not" for false) it
# needs before it runs and makes true when it succeeds.
# The grammar, the tree pictures and the help text all read this file.
# Each skill's lexicon is how people talk about it, so the tolerant reading
# (dialogue/language/tolerant.py) understands everyday words: an action's verbs,
# the nouns for its step ("the lifting"), and what it `acts_on`; a condition's
# words when it holds (`holds`) and when it does not (`fails`), said of what it
# is `about`, or on their own (`holds_alone`, `fails_alone`).
# `things` are what the task is about and the words people use for them; "it"
# is the last one mentioned, else the object.
things:
  object: [object, cup, mug, item, thing, cube, glass, bottle, piece, beaker, orange thing, orange block, orange cube, little block, small block, little cube, small cube, little thing, small thing]
  obstacle: [obstacle, box, block, blocker, obstruction, barrier, blue thing, blue box, blue block, thing in the way]
  arm: [arm, gripper, hand, robot, claw]
  table: [table, tabletop, desk]
skills:
  - id: FreeArmFromUnderneathTable
    kind: action
    spoken: [free arm, free the arm, free arm from underneath table, free the arm from under the table]
    description: Move the arm out from under the table top into the free space above it.
    achieves: [not ArmBlockedByTable]
    lexicon:
      verbs: [free, get out, come out, move out, pull out, bring out, take out, unstick, untuck, unfold, lift out, raise out, get clear, back out, get free]
      nouns: [freeing, free arm, free, out from under, out from underneath, out of under]
      acts_on: arm
  - id: ReachObjectWithArm
    kind: action
    spoken: [reach object, reach the object, reach for the object]
    description: Move the open gripper around the object on the table.
    needs: [not ArmBlockedByTable, ObstacleRemoved]
    achieves: [ObjectReachedWithArm]
    lexicon:
      verbs: [reach, reach for, reach out to, go to, move to, get to, go for, go and get, go get, go over and get, approach, move towards, go over to, head to, get close to, get near, go near, move over to]
      nouns: [reach, reaching, approach]
      acts_on: object
  - id: GraspObjectWithGripper
    kind: action
    spoken: [grasp object, grasp the object, grab the object, grab object]
    description: Close the gripper on the object.
    needs: [ObjectReachedWithArm]
    achieves: [ObjectGraspedWithGripper]
    lexicon:
      verbs: [grasp, grab, grip, take hold of, get hold of, hold, close the gripper on, close the hand on, close the fingers on, close on, seize, clutch, catch, take, clamp, squeeze, pinch]
      nouns: [grasp, grasping, grab, grabbing, grip, gripping, holding]
      acts_on: object
  - id: LiftObjectFromTableWithArm
    kind: action
    spoken: [lift object, lift the object]
    description: Lift the grasped object off the table.
    needs: [ObjectGraspedWithGripper]
    lexicon:
      verbs: [lift, raise, lift up, raise up, hold up, pick up, take up, elevate, bring up, hoist, get up, lift off, pick off, take off the table]
      nouns: [lift, lifting, raising]
      acts_on: object
  - id: InspectObjectWhileLiftedFromTable
    kind: action
    spoken: [inspect object, inspect the object]
    description: Turn the lifted object in view of the camera.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectInspectedWhileLiftedFromTable]
    lexicon:
      verbs: [inspect, look at, have a look at, take a look at, have a squiz at, have a gander at, have a peek at, look over, examine, scan, study, view, observe, check out, peek at, look, check]
      nouns: [inspect, inspection, inspecting, look, looking]
      acts_on: object
  - id: PlaceObjectOnTable
    kind: action
    spoken: [place object, place the object, place the object on the table, put the object back]
    description: Put the object back where it was taken from and release it.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectPlacedOnTable]
    lexicon:
      verbs: [place, put back, put down, set down, put back down, set back, place back, return, bring back, lower, lay down, put on the table, release, let go of, pop down, pop back, set on the table, leave on the table, put on]
      nouns: [place, placing, putting back, putting down, put back, put down, placement, setting down, placing back]
      acts_on: object
  - id: PlaceObjectFurtherAwayOnTable
    kind: action
    spoken: [place object further away, place the object further away]
    description: Put the object down further away on the table and release it.
    needs: [ObjectGraspedWithGripper]
    achieves: [ObjectPlacedOnTable]
    lexicon:
      verbs: [place further away, put further away, put further, place further, put farther, place farther, put somewhere further, put it further, put down further away, set down further away, place farther away, put farther away, move further away, place somewhere else, put somewhere else]
      nouns: [place further away]
      acts_on: object
  - id: RemoveObstacleWithGripper
    kind: action
    spoken: [remove obstacle, remove the obstacle]
    description: Push the obstacle out of the way to the object.
    needs: [not ArmBlockedByTable]
    achieves: [ObstacleRemoved]
    lexicon:
      verbs: [remove, deal with, sort out, push aside, push away, push out of the way, move out of the way, move aside, move away, take away, get rid of, shift, shift aside, bump aside, bump, knock aside, knock out of the way, knock out of the road, yeet, get out of the way, get out the way, get out of there, move out of the road, push out of the road, clear, clear away, shove, shove aside, push, nudge, move, clear the way, clear the path, clear path, clear way, slide away, knock aside, get out of the way, put aside, set aside]
      nouns: [removal, removing, clearing]
      acts_on: obstacle
  - id: Idler
    kind: action
    spoken: [reset, go to idle]
    description: Return the arm to its idle pose.
    lexicon:
      verbs: [reset, go to idle, idle, go home, return home, return to rest, go to rest, park]
      nouns: [rest step, rest position, resting position, rest pose, resting pose, idle position, idle pose, home position, starting position, start position, neutral position, idle resting position, reset step, reset, resetting, idle, home]
      acts_on: arm
  - id: ObstacleRemoved
    kind: condition
    spoken: [obstacle removed, the obstacle is removed, the obstacle removed]
    description: Nothing blocks the path from the arm to the object.
    lexicon:
      about: obstacle
      holds: [removed, gone, out of the way, out the way, out of the road, cleared, moved away, moved, pushed aside, taken away, not there, away, clear]
      fails: [in the way, in way, in the road, still there, there, blocking, blocks, present, in front, remains, still in the way, blocking the way, blocking the path]
      holds_alone: [way is clear, path is clear, nothing is in the way, nothing in the way, nothing is blocking, nothing blocks, way is free, path is free, coast is clear]
      fails_alone: [check for the box, check for the obstacle, check for obstacles, look for the box, look for obstacles, something is in the way, something blocks the way, something block the way, something in the way, something is blocking, something blocks the way, way is blocked, path is blocked, blocked]
  - id: ObjectReachedWithArm
    kind: condition
    spoken: [object reached, the object is reached, the object reached]
    description: The open gripper is around the object.
    lexicon:
      about: object
      holds: [reached, reach, got to, gets to, next to, around, at]
      fails: [missed, misses, out of reach]
  - id: ObjectGraspedWithGripper
    kind: condition
    spoken: [object grasped, the object is grasped, the object grasped]
    description: The object is held between both fingers.
    lexicon:
      about: object
      holds: [grasped, held, gripped, grabbed, in the gripper, in the hand, got hold of, holding, got hold]
      fails: [dropped, slipped, slips, drops, not held, loose]
      holds_alone: [has the cup, has the object, has the mug, has got the cup, has got it, got the cup, is holding the cup, is holding it, has hold of it, has a grip on it, has it in the gripper]
  - id: ObjectInspectedWhileLiftedFromTable
    kind: condition
    spoken: [object inspected, the object is inspected, the object inspected]
    description: The object was inspected while lifted from the table.
    lexicon:
      about: object
      holds: [inspected, inspect, looked at, examined, checked, checked out, seen, scanned, had a look at, had a good look at, had a proper look at, had a proper look, had a good look, had a look, looked over, gone over, checked over]
      fails: []
  - id: ObjectPlacedOnTable
    kind: condition
    spoken: [object placed, object placed on table, the object is placed on the table, the object placed on the table, the object is placed, the object is back on the table]
    description: The object rests on the table, released, after it was inspected.
    lexicon:
      about: object
      holds: [placed, on the table, back on the table, put back, back, down, set down, returned, back in place, put down, back where it was, on table, in its place]
      fails: [still up, in the air, not back]
  - id: ArmBlockedByTable
    kind: condition
    spoken: [arm blocked by table, the arm is blocked by the table]
    description: The arm is under the table top, where the table blocks it.
    lexicon:
      about: arm
      holds: [blocked, stuck, under the table, underneath the table, trapped, below the table]
      fails: [free, out, clear]
