"""The everyday ways of saying each session command, as data: the phrases `session_phrases` matches.

Each command is a list of phrases, matched on whole words, longest first;
save, load and new take a name after their phrase; yes and no answer an
open question; the keywords find a question said in its own words.
"""

from __future__ import annotations

PHRASES: dict[str, list[str]] = {
    "redo": ["undo the undo", "undo that undo", "redo", "redo that", "do that change again", "put that change back",
             "bring that change back", "bring it back", "re do", "that change back", "the change back", "ctrl y",
             "control y", "undo the last undo", "what you undid", "what you just undid", "bring back what you undid", "bring back what i undid", "un undo", "what i undid",
             "bring back what", "the undone change", "do again what you undid", "do again the thing you undid"],
    "undo": ["undo", "go back", "take that back", "take it back", "revert", "revert that", "oops", "whoops", "scratch that",
             "cancel that", "cancel the last change", "reverse", "reverse that", "step back", "back up", "undo that",
             "that was wrong", "that is wrong", "that was a mistake", "i made a mistake", "not like that", "un do",
             "go back one", "roll back", "rollback", "take back", "change it back", "change that back", "ctrl z", "control z",
             "cmd z", "make back", "back one", "what i had before", "how i had it", "the way i had it", "undo what i did", "back the way it was", "back how it was", "back as it was",
             "back the way they were", "back how they were", "back as they were", "back to how it was"],
    "reset_scene": ["reset the scene", "reset scene", "reset the world", "reset world", "reset the table",
                    "reset everything", "reset the room", "reset the simulation", "reset the set up", "reset the setup",
                    "start over with the scene", "start the scene again", "put the box back", "put the obstacle back",
                    "put the block back", "put everything back", "put it all back", "put things back",
                    "everything back to how it started", "everything back to the start", "back to how it started",
                    "back to how it was at the start", "back to the beginning", "set the scene again", "set it up again",
                    "set up again", "set up the scene again", "restore the scene", "restore the world",
                    "reset the box", "bring the box back", "return the box", "scene reset", "world reset",
                    "move the box back", "put the box where it was", "put the box back where it was",
                    "put the block back where it was", "put back the box", "put back the block", "reset the objects", "restart the scene", "restart the world",
                    "set it all up again", "set the scene up again", "set everything up again", "set up the table again",
                    "set the table up again", "reset the cup and the box", "reset the box and the cup"],
    "history": ["what did i change", "what have i changed", "what did we change", "what have we changed",
                "what did you learn", "what have you learned", "what have you learnt", "what did you learnt",
                "what changed", "what has changed", "what is different", "what is new", "history", "changes so far",
                "what have we done", "what did we do", "what did i teach", "what have i taught", "what did i tell you",
                "list the changes", "show the changes", "show me the changes", "show changes", "my changes",
                "what was changed", "the changes", "hx", "what did i do", "what have i done", "changelog",
                "log of changes", "what you learned", "what you learnt", "what you have learned", "what you have learnt",
                "the last thing i did", "what was the last thing", "what i have changed", "what i showed you", "what i changed", "teaching history"],
    "list_skills": ["what can you do", "what skills", "what are your skills", "what do you know", "what actions",
                    "list skills", "list the skills", "your skills", "what are you able", "what can the robot do",
                    "what can it do", "which skills", "which actions", "what can you", "skills list", "list of skills",
                    "what moves", "what things can you do", "what are you capable", "what do you do",
                    "list actions", "list the actions", "what conditions", "list conditions", "what checks"],
    "help": ["help", "how does this work", "what can i say", "what do i say", "what should i say", "i am lost",
             "i am confused", "confused", "how do i", "i do not know what", "i do not understand", "instructions",
             "what now", "what do i do", "what do i do now", "what should i do", "how do i use", "how does it work",
             "what can i do", "explain", "tutorial", "guide me", "sos"],
    "show": ["show the tree", "show me the tree", "show the task", "show me the task", "show the steps",
             "show me the steps", "show the plan", "show me the plan", "show it", "show me what you have",
             "display the tree", "display the steps", "display the task", "print the tree", "print the steps",
             "draw the tree", "what does the tree look like", "what does it look like", "what is the plan",
             "what are the steps", "where are we", "the tree", "list the steps", "what have we got", "what is the tree",
             "see the tree", "see the steps", "view the tree", "view the steps", "show tree", "show steps",
             "show the behaviour", "read the steps", "read me the steps", "read back the steps", "recap",
             "what is the task", "what does the task look like", "what is in the tree", "show the current tree",
             "show me", "show", "display", "overview", "summary", "what are the steps now"],
    "execute": ["run it", "run", "run the task", "run the tree", "run that", "run this", "try it", "try that", "try",
                "try again", "try it again", "try once more", "try one more time", "go ahead", "let us see", "let us see it",
                "lets see", "execute", "execute it", "start it", "start the task", "do it", "do the task",
                "do it again", "give it a go", "give it a try", "give it a whirl", "give it a shot", "have a go",
                "have another go", "another go", "test it", "test", "test the task", "perform", "perform the task",
                "go on then", "carry on", "carry on with the rest", "resume", "continue",
                "give it a burl", "have a crack", "have another crack", "give it a crack", "another crack", "have a burl",
                "give it another go", "give it another try", "have another try",
                "keep going", "proceed", "finish the task", "finish it", "off we go", "have a try", "try it again now", "begin", "let it run", "run again",
                "run it again", "show me how you do it", "show me what you can do", "do your thing", "off you go",
                "let us go", "lets go", "make it happen", "rerun", "re run", "go for it",
                "carry out the task", "do the thing", "see if it works", "see it", "let us try", "let us try it",
                "lets try", "try it out", "try it now", "run it now", "do the job", "go on", "start the robot", "play",
                "hit it", "try running it", "give it a spin", "do the whole thing", "run the whole thing", "launch it",
                "launch", "let it rip", "show me it working", "run it and see", "let us run it", "start running",
                "run through it", "do a test run", "test run", "do a run", "do a trial", "trial run", "dry run",
                "let me see you do it", "let me see it", "show me it", "go through it", "go through the steps",
                "try it out now", "set it going", "get going", "start it up", "fire away", "crack on"],
}
SAVE = ["keep this one as", "save this one as", "call this one", "name this one", "save this one", "store this one as",
        "save it as", "save this as", "save the task as", "save the tree as", "save as", "save under", "save it under",
        "save it with the name", "save with the name", "save it called", "save", "store it as", "store as", "keep it as",
        "keep this as", "remember this as", "remember it as", "call it", "name it", "call this", "name this",
        "save the task", "save this", "save it", "store it", "store", "keep it"]
LOAD = ["reopen", "open the saved", "load the saved", "open my saved", "bring back the saved", "bring back the task", "bring back the saved task", "fetch the task", "load the saved task", "load the saved tree", "load the task", "load the tree", "load saved", "load",
        "open the saved task", "open the saved tree", "open the task", "open the tree", "open saved",
        "use the saved task", "use the saved tree", "bring up the task", "bring up", "get the saved task",
        "get the saved tree", "reload", "load up", "switch to the task", "switch to", "go to the task"]
NEW = ["begin a fresh task", "begin a fresh one", "clear everything and start fresh", "wipe it and start",
        "scrap it and start", "scrap this and start", "clear it and start", "wipe the slate", "clean slate", "blank slate",
        "start a fresh one", "start a fresh task", "a fresh task", "fresh one", "start a new task", "start a new tree", "start a new one", "new task", "new tree", "make a new task",
        "make a new tree", "create a new task", "create a new tree", "begin a new task", "begin a new one",
        "a new task", "start fresh", "start from scratch", "from scratch", "fresh start", "blank task", "empty task",
        "clear everything and start", "brand new task", "new one", "start new task"]
NAME_LEADS = ("called", "named", "as", "under", "with", "the", "name", "a", "of", "to", "task", "tree", "saved",
              "one", "behaviour", "up", "my task", "this")
YES = ["yes", "yeah", "yep", "yes proceed", "yes go ahead", "yup", "yes please", "sure", "ok", "okay", "do it", "go on", "correct", "please do",
        "that is right", "absolutely", "aye", "of course", "right", "exactly", "affirmative", "fine", "yes do it",
        "go ahead", "sounds good", "that is it", "that is correct", "definitely", "indeed", "please", "yeh", "ya",
        "uh huh", "alright", "all right", "certainly", "confirmed", "confirm", "i confirm", "yes confirmed", "y", "k", "kk", "yass", "sure thing", "why not", "perfect",
        "good", "great", "lovely", "brilliant", "spot on", "yes that is right", "correct yes", "that is what i meant"]
NO = ["no", "nope", "nah", "do not", "cancel", "never mind", "nevermind", "wrong", "not that", "neither", "leave it",
      "no thanks", "no thank you", "not really", "negative", "incorrect", "that is wrong", "that is not right",
      "that is not what i meant", "not what i meant", "no way", "n", "nay", "not quite", "forget it", "stop asking",
      "none", "none of them", "neither of them", "not right", "no no", "not"]


# Said alone, these mean "run it again"; inside a longer clause they only repeat its verb ("grasp again").
ALONE_AGAIN = {("again",), ("once", "more"), ("one", "more", "time"), ("again", "please"), ("go",), ("send", "it"),
               ("go", "go", "go"), ("lets", "go"), ("ready", "go"), ("retry",),
               ("retry", "it"), ("and", "retry"), ("then", "retry"), ("and", "try", "again")}

TAKE_BACK = {"remove", "delete", "cancel", "scrap", "forget", "drop", "ditch", "lose", "bin", "reverse", "revert",
             "undo", "rid", "erase", "discard", "unmake", "kill", "remove"}
CHANGES = [tuple(p.split()) for p in ("last change", "last changes", "last edit", "last edits", "last thing", "last two",
                                         "last 2", "last three", "last 3", "previous change", "latest change", "that change",
                                         "my change", "the change", "those changes", "these changes", "last modification",
                                         "recent change", "my last", "that edit", "the edit")]
ASKING = {"what", "which", "wat", "wot", "whats", "did", "have", "how", "remind", "tell", "summarize", "summarise",
          "review", "recap", "list", "any", "where", "last"}
KEYWORDS: list[tuple[str, set[str], set[str]]] = [
    # (command, words of which one must be said, words of which one must also be said; empty: none needed)
    ("history", {"change", "changed", "changes", "chnages", "learn", "learned", "learnt", "learning", "added", "add",
                "modified", "modify", "taught", "teach", "told", "edits", "edit", "history", "remembered", "different",
                "modification", "modifications", "altered", "alteration", "alterations"},
    {"what", "which", "wat", "wot", "did", "have", "last", "summarize", "summarise", "review", "remind", "recap", "list"}),
    ("list_skills", {"skills", "abilities", "capabilities", "able", "capable", "skill", "actions"}, set()),
    ("list_skills", {"do", "can"}, {"what", "which", "wat", "wot"}),
    ("help", {"help", "lost", "confused", "options", "commands", "stuck", "manual"}, set()),
    ("help", {"type", "say", "use", "work", "works", "meant"}, {"how", "what", "wat"}),
    ("show", {"steps", "tree", "plan", "task", "list", "sequence", "order"}, {"what", "wat", "show", "display", "see",
                                                                            "view", "print", "read", "list"}),
]
