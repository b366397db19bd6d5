"""Everyday words: fillers and politeness, the words of a stop, glue, and the ordinary words that are not BTUF's.

The tolerant reading (`tolerant`) strips fillers and polite frames, stops on
the stop words, and tells a clause about the task (BTUF's words and glue)
from one about something else (a word that is neither).
"""

from __future__ import annotations

FILLERS = {"um", "uh", "uhm", "erm", "er", "hmm", "hm", "ah", "oh", "eh", "mm", "please", "kindly", "dear", "lol", "very",
            "lmao", "thanks", "thank", "just", "actually", "ok", "okay", "so", "well", "right", "hey", "robot", "buddy",
            "mate", "love", "sweetie", "now", "like", "basically", "really", "quickly", "pal", "alright", "bit",
            "maybe", "perhaps", "yeah", "yes", "hi", "hello", "cheers", "ta", "good", "great", "nice", "cool", "yolo"}
POLITE = [("could", "you"), ("can", "you"), ("would", "you"), ("will", "you"), ("i", "want", "you", "to"),
          ("i", "would", "like", "you", "to"), ("i", "need", "you", "to"), ("you", "should"), ("you", "need", "to"),
          ("you", "have", "to"), ("i", "want", "it", "to"), ("it", "should"), ("let", "us"), ("we", "need", "to"),
          ("be", "so", "good", "as", "to"), ("would", "you", "be", "so", "kind", "as", "to"), ("do", "me", "a", "favour"),
          ("for", "me"), ("thank", "you"), ("if", "you", "would"), ("if", "you", "do", "not", "mind"), ("the", "robot", "should"),
          ("i", "would", "like", "it", "to"), ("make", "it"), ("have", "it"), ("tell", "it", "to"), ("get", "it", "to")]
STOP_WORDS = {"stop", "halt", "freeze", "abort", "wait", "whoa", "woah", "enough", "pause", "cease", "stahp", "stopp", "stp",
              "stopping", "stopped", "halting"}
STOP_PAIRS = {("hold", "on"), ("hang", "on"), ("pull", "up"), ("kill", "it"), ("stop", "it"), ("cut", "it"), ("hold", "up"), ("stand", "still"), ("emergency",), ("no", "no"),
              ("stay", "still"), ("dont", "move"), ("do", "not", "move"), ("hold", "your")}
STOP_WORDS |= {"desist", "brake", "brakes", "stahp", "estop"}
# Words that stop even while nothing runs (a "wait" then may start a question: "wait, what did you change?").
FIRM_STOPS = STOP_WORDS - {"wait", "whoa", "woah"}
HOLD = (["hold"], ["hold", "it"], ["hold", "still"], ["hold", "it", "right", "there"], ["hold", "it", "there"])
MOMENTS = [("one", "second"), ("a", "second"), ("a", "moment"), ("one", "moment"), ("a", "minute"), ("one", "minute"),
            ("a", "sec"), ("one", "sec"), ("a", "tick"), ("a", "mo"), ("a", "bit")]
# Said while the arm moves, these stop it too.
RUNNING_STOPS = {("that", "will", "do"), ("that", "is", "it"), ("cancel", "the", "run"), ("cancel", "that", "run"),
                 ("end", "the", "run"), ("end", "it"), ("quit", "it"), ("turn", "it", "off"), ("switch", "it", "off"),
                 ("turn", "off"), ("switch", "off"), ("shut", "it", "down"), ("shut", "down"), ("power", "off"),
                 ("power", "down"), ("stay", "put"), ("stand", "down"), ("hands", "off"), ("watch", "out"),
                 ("look", "out"), ("careful",), ("one", "moment"), ("a", "moment"), ("one", "second"), ("a", "second"),
                 ("a", "sec"), ("one", "sec"), ("do", "not", "do", "that"), ("oi",), ("hey", "hey"), ("easy", "easy"),
                 ("red", "light"), ("mind", "the"), ("not", "like", "that"), ("too", "fast"), ("no", "more"),
                 ("leave", "it"), ("put", "the", "brakes"), ("that", "is", "wrong"), ("wrong", "way"), ("kill",), ("quit",)}

MINE = {"task", "tasks", "tree", "steps", "step", "changes", "change", "instructions", "mistake", "fault", "last",
        "list", "cup", "mug", "object", "first", "fix", "own", "way", "plan", "question", "answer"}
PLACES = {"on", "onto", "at", "over", "into", "in", "under", "to", "for", "of", "with", "towards", "near", "beside", "behind"}

# Everyday words that glue a sentence together; a clause made of these and BTUF's words is about the task.
GLUE = {
    "the", "and", "you", "your", "yours", "for", "with", "from", "into", "onto", "over", "under", "out", "off", "that",
    "this", "these", "those", "there", "here", "then", "than", "them", "they", "their", "our", "ours", "his", "her",
    "him", "she", "its", "are", "was", "were", "been", "being", "have", "has", "had", "having", "does", "did", "doing",
    "will", "would", "shall", "should", "can", "could", "may", "might", "must", "not", "all", "any", "some", "each",
    "very", "too", "also", "again", "now", "just", "only", "even", "still", "yet", "about", "around", "after", "before",
    "while", "when", "once", "where", "what", "which", "who", "whom", "how", "why", "because", "since", "until", "like",
    "such", "more", "most", "less", "few", "much", "many", "own", "same", "other", "another", "both", "either", "every",
    "please", "thanks", "thank", "dear", "love", "okay", "right", "well", "yes", "yeah", "nope", "want", "need", "like",
    "let", "lets", "get", "got", "make", "made", "put", "take", "give", "keep", "use", "try", "see", "say", "said",
    "think", "know", "mean", "meant", "wish", "hope", "sure", "really", "actually", "maybe", "perhaps", "probably",
    "little", "bit", "lot", "way", "time", "thing", "things", "one", "ones", "way", "bit", "gently", "carefully",
    "slowly", "quickly", "properly", "nicely", "safely", "again", "back", "down", "away", "next", "last", "first",
    "good", "nice", "great", "fine", "lovely", "able", "going", "gonna", "wanna", "come", "came", "goes", "went",
    "done", "doing", "ready", "also", "too", "along", "onto", "upon", "within", "without", "across", "through", "table",
    "work", "works", "hold", "held", "holding", "ever", "never", "always", "often", "sometimes", "already", "soon",
    "goal", "aim", "edit", "edits", "fix", "retry", "anything", "afterwards", "instead", "rather", "order", "failure",
    "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "moment", "minute", "whole", "needed",
    "however", "best", "handle", "happened", "simply", "sense", "makes", "suppose", "sort", "type", "available",
    "commands", "options", "routine", "morning", "today", "safety", "motion", "tidy", "ugh", "umm", "uhh", "idk",
    "undone", "undid", "previous", "previously", "modification", "modifications", "error", "mistake", "change",
    "changes", "changed", "earlier", "recent", "recently", "latest", "using", "used", "uses", "condition",
    "wanted", "wants", "intended", "mind", "minded", "decided", "rather", "prefer", "preferred",
    "part", "parts", "bits", "sequence", "series", "process", "procedure", "itself", "herself", "himself", "themselves", "wherein", "whereby", "whereupon",
}


# Other ordinary words, not BTUF's and not glue (off-topic things people ask for): never typos of BTUF's
# words, however close they look ("window" is not "winder"), and foreign to the task.
OTHER_WORDS = {
    "send", "sent", "yolo", "quit", "sec", "secs", "tick", "power", "watch", "mind", "careful", "horses", "brakes", "light", "remember", "perform", "performing",
    "alright", "apart", "ask", "asked", "bank", "bed", "begin", "better", "bottom", "break", "bro", "brother",
    "burn", "buy", "call", "cat", "chair", "cheers", "clap", "clean", "close", "coffee", "computer", "cook", "dad",
    "dance", "date", "delete", "different", "dinner", "dishes", "doctor", "dog", "door", "drink", "dude", "eat",
    "email", "everything", "fast", "faster", "father", "feed", "file", "files", "finished", "fire", "flip", "floor",
    "flowers", "fold", "food", "fridge", "front", "gave", "guys", "haha", "hand", "hard", "harder", "head", "hello",
    "hit", "hmm", "holds", "joke", "jump", "kept", "kick", "kitchen", "knew", "knife", "lap", "later", "laundry",
    "left", "light", "lights", "lmao", "logs", "lol", "look", "looks", "mate", "medicine", "money", "mother", "mum",
    "music", "name", "neither", "none", "nothing", "nurse", "open", "password", "phone", "pills", "pizza", "play",
    "reboot", "remind", "run", "says", "second", "sell", "shut", "shutdown", "side", "sing", "sister", "sleep",
    "slow", "slower", "smash", "something", "song", "sorry", "speed", "start", "started", "stuff", "switch",
    "system", "talk", "tea", "tell", "tells", "throw", "together", "told", "tomorrow", "top", "turn", "twice",
    "wall", "wash", "water", "wave", "weather", "whilst", "window", "worked", "world", "wrong",
}
COMMON_WORDS = GLUE | OTHER_WORDS  # never corrected
