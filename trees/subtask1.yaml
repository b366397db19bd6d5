# BTUF behaviour tree. Check it with: btuf check FILE
btuf_tree: 1
name: subtask 1
mode: guided
next_id: 13
root:
  kind: fallback
  id: n5
  role: root
  label: subtask 1
  children:
  - kind: sequence
    id: n3
    role: behaviour
    label: subtask 1
    children:
    - kind: fallback
      id: n2
      role: goal
      label: goal
      children:
      - kind: condition
        id: n7
        skill: ObjectPlacedOnTable
      - kind: sequence
        id: n1
        role: steps
        label: steps
        children:
        - kind: action
          id: n8
          skill: FreeArmFromUnderneathTable
        - kind: action
          id: n9
          skill: ReachObjectWithArm
        - kind: action
          id: n10
          skill: LiftObjectFromTableWithArm
        - kind: action
          id: n11
          skill: InspectObjectWhileLiftedFromTable
        - kind: action
          id: n12
          skill: PlaceObjectOnTable
    - kind: action
      id: n4
      skill: Idler
      role: reset
  - kind: action
    id: n6
    skill: Idler
    role: reset
