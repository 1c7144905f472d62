"""Word lists of instruction generator v3: v2's lists (lexicon.py) grown the way R2R annotators write.

Every list extends its v2 namesake, so v3 can say everything v2 says and more: verbs and verb
phrases of walking, turning, passing and stopping, adverbs and discourse fillers, distance hedges,
door words, and more synonyms for each room type, furniture category and colour. Names that are
true only under a condition live in tables the namer checks (``*_IF``); no word here claims a
material, condition or object the scene does not hold. Agents never read this module.
"""

from __future__ import annotations

from vlnce_gym.episodes.language import lexicon as v2


def _grow(base: dict[str, tuple[str, ...]], extra: dict[str, tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
    """``base`` with each key's ``extra`` names appended (every key of ``base`` kept)."""
    return {k: tuple(v) + tuple(extra.get(k, ())) for k, v in base.items()}


def _plain(names: dict[str, tuple[str, ...]], times: int) -> dict[str, tuple[str, ...]]:
    """Each key's own word ``times`` more often (the plain name stays the commonest, as in R2R)."""
    return {k: v + (k,) * times for k, v in names.items()}


ROOM_NAMES = _plain(_grow(v2.ROOM_NAMES, {
    "living room": ("living-room", "lounge room", "main room", "common room", "great room",
                    "sitting area", "family area", "parlor", "parlour", "day room"),
    "kitchen": ("kitchen", "galley", "cookery", "kitchen zone", "cooking space", "food prep area"),
    "bedroom": ("bed room", "sleeping room", "sleeping quarters", "bedroom area", "resting room",
                "sleeping space", "bedroom"),
    "bathroom": ("bath room", "wash room", "lav", "bathing room", "toilets", "washing room"),
    "dining room": ("dinette", "dining hall", "breakfast room", "eating room", "dining spot",
                    "dining nook", "meal area"),
    "hallway": ("hall way", "walkway", "connecting corridor", "hall area", "passage way",
                "corridor area", "gangway", "thoroughfare"),
    "office": ("study room", "work area", "computer area", "home study", "work space", "studio",
               "workroom", "desk room", "home workspace"),
    "laundry room": ("laundry space", "utility area", "washing area", "laundry nook",
                     "utility space", "laundry corner", "wash area"),
}), 6)
# Names true only when the room holds a category: (category, name).
ROOM_NAMES_IF_HAS = {
    "living room": v2.ROOM_NAMES_IF_HAS["living room"] + (("tv", "tv area"), ("tv", "tv lounge"),
                                                          ("sofa", "room with the couch")),
    "bathroom": v2.ROOM_NAMES_IF_HAS["bathroom"] + (("shower", "shower room"),
                                                    ("toilet", "water closet"),
                                                    ("bathtub", "room with the bath")),
    "office": v2.ROOM_NAMES_IF_HAS["office"] + (("bookshelf", "reading room"),
                                                ("desk", "room with the desk")),
    "kitchen": (("stove", "cooking room"), ("fridge", "room with the fridge")),
    "bedroom": (("wardrobe", "room with the wardrobe"),),
    "dining room": (("table", "room with the dining table"),),
    "laundry room": (("washer", "washing room"), ("dryer", "drying room")),
}
# Room adjectives true of a room's area rank, shape and how many pieces it holds.
ROOM_SIZE_WORDS = {"large": v2.ROOM_SIZE_WORDS["large"] + ("sizeable", "generous", "open",
                                                           "wide", "biggest", "largest", "grand"),
                   "small": v2.ROOM_SIZE_WORDS["small"] + ("modest", "snug", "cosy", "cozy",
                                                           "poky", "smallest", "pokey")}
ROOM_SHAPE_WORDS = {"long": ("long", "narrow", "elongated", "long and narrow", "stretched-out",
                             "lengthy"),
                    "square": ("square", "squarish", "boxy", "square-shaped")}
ROOM_FULL_WORDS = {"full": ("well furnished", "busy", "crowded", "furnished", "fully furnished",
                            "cluttered"),
                   "bare": ("sparse", "bare", "nearly empty", "mostly empty", "sparsely furnished",
                            "empty-looking", "plain")}

OBJECT_NAMES = _grow(v2.OBJECT_NAMES, {
    "sofa": ("divan", "lounge sofa", "sofa couch", "comfy couch", "upholstered sofa"),
    "armchair": ("club chair", "upholstered chair", "comfy chair", "reading chair",
                 "padded chair"),
    "coffee table": ("centre table", "center table", "lounge table", "tea table", "sofa table"),
    "tv": ("telly", "television set", "screen", "tv monitor", "telly set"),
    "table": ("dining set", "eating table", "breakfast table", "table and chairs",
              "family table"),
    "chair": ("plain chair", "straight chair", "single chair",
              "simple chair"),
    "office chair": ("task chair", "work chair", "spinning chair", "chair on wheels",
                     "wheeled chair"),
    "fridge": ("refrigerator unit", "fridge unit", "fridge-freezer"),
    "stove": ("range cooker", "cook top", "oven range", "stove top", "hotplate"),
    "sink": ("hand basin", "wash-basin", "wash sink", "basin sink"),
    "counter": ("work surface", "bench top", "counter space", "kitchen worktop", "benchtop",
                "work top"),
    "toilet": ("toilet seat", "toilet pan"),
    "bathtub": ("bath", "soaking tub", "bath-tub", "tub"),
    "shower": ("shower booth", "shower area", "shower unit", "shower cabinet", "shower box"),
    "bed": ("bed frame", "sleeping bed", "mattress", "bed"),
    "nightstand": ("bedside stand", "night-stand", "bedside drawer", "bed table",
                   "bedside unit"),
    "wardrobe": ("clothes closet", "wardrobe cabinet", "clothes cabinet", "closet unit",
                 "tall cupboard"),
    "desk": ("work table", "study table", "computer table", "writing table", "workstation",
             "workdesk"),
    "bookshelf": ("book rack", "shelf unit", "book stand", "bookstand", "book cabinet",
                  "set of shelves"),
    "cabinet": ("storage unit", "cupboard unit", "console", "hutch", "buffet"),
    "plant": ("planter", "flower pot", "house plant", "leafy plant", "greenery", "potted tree",
              "pot with a plant"),
    "lamp": ("floor light", "lamp stand", "standing light", "light stand",
             "uplighter"),
    "rug": ("floor rug", "throw rug", "floor mat", "carpet"),
    "painting": ("wall hanging", "framed painting", "frame", "artpiece", "piece of art",
                 "framed print"),
    "mirror": ("glass mirror", "hanging mirror", "vanity mirror"),
    "washer": ("washing unit", "laundry washer", "front loader", "front-loading washer",
               "washing appliance"),
    "dryer": ("drying machine", "clothes drier", "tumble drier", "laundry dryer"),
})
PLURALS = {**v2.PLURALS, "telly": "tellies", "set of shelves": "sets of shelves",
           "pot with a plant": "pots with plants",
           "table and chairs": "tables with chairs", "piece of art": "pieces of art",
           "chair on wheels": "chairs on wheels", "greenery": "plants"}
# Names true only of some pieces: a sink in a kitchen, a bathroom's sink, a long sofa.
OBJECT_NAMES_IN_ROOM = {("sink", "kitchen"): ("kitchen sink", "sink basin"),
                        ("sink", "bathroom"): ("bathroom sink", "vanity basin", "vanity"),
                        ("counter", "kitchen"): ("kitchen counter", "kitchen bench"),
                        ("table", "dining room"): ("dining table", "dinner table"),
                        ("table", "kitchen"): ("kitchen table",),
                        ("cabinet", "bathroom"): ("bathroom cabinet",),
                        ("cabinet", "kitchen"): ("kitchen cabinet",)}
SMALL_OBJECT_NAMES = {"sofa": ("loveseat", "love seat"), "bed": ("single bed",),
                      "table": ("small table",)}
LARGE_OBJECT_NAMES = {"sofa": ("big sofa",), "bed": ("big bed", "larger bed")}

OBJECT_SIZE_WORDS = {"large": ("big", "large", "larger", "bigger", "huge", "massive", "oversized",
                               "giant", "biggest", "largest", "hefty"),
                     "small": ("small", "little", "smaller", "tiny", "compact", "mini",
                               "smallest", "petite", "dinky")}
OBJECT_HEIGHT_WORDS = {"tall": ("tall", "high", "towering", "tall standing", "lofty"),
                       "low": ("low", "short", "squat", "low-slung", "knee-high", "low-lying")}
OBJECT_SHAPE_WORDS = {"long": ("long", "elongated", "rectangular", "wide", "lengthy"),
                      "square": ("square", "squarish", "square-shaped", "boxy")}
# Categories whose footprint shape is worth a word.
SHAPED = ("sofa", "coffee table", "table", "counter", "desk", "bookshelf", "cabinet", "rug",
          "bed", "wardrobe")

COLOR_WORDS = _grow(v2.COLOR_WORDS, {
    "red": ("scarlet", "cherry red", "ruby", "wine red", "tomato red", "rich red"),
    "white": ("pearl white", "milky white", "chalk white", "pure white", "whitish", "clean white"),
    "brown": ("coffee coloured", "mocha", "tan brown", "hazel", "chocolate brown", "russet"),
    "grey": ("dove grey", "steel grey", "stone grey", "pewter", "graphite", "smoky grey"),
    "blue": ("navy", "royal blue", "sky blue", "azure", "sapphire", "navy blue"),
    "green": ("emerald", "sage", "lime green", "jade", "bottle green", "leaf green"),
    "black": ("pitch black", "onyx", "coal black", "inky black", "blackish", "midnight black"),
    "yellow": ("canary yellow", "butter yellow", "ochre", "gold", "pale yellow", "bright yellow"),
    "beige": ("buff", "oatmeal", "fawn", "ecru", "biscuit", "light beige"),
    "orange": ("pumpkin", "apricot", "copper", "terracotta", "bright orange", "orangish"),
    "purple": ("lavender", "lilac", "grape", "eggplant", "amethyst", "deep purple"),
    "pink": ("hot pink", "fuchsia", "coral", "bubblegum pink", "rosy", "baby pink"),
})

DOOR_WORDS = v2.DOOR_WORDS + ("door", "doorway") * 4 + ("open door", "doorframe", "entry", "way through", "open doorway",
                              "gap", "opening in the wall", "door opening", "passage",
                              "entry point", "arch", "portal")
WALK_VERBS = v2.WALK_VERBS + ("sidle", "edge", "glide", "wend your way", "pad", "traipse",
                              "tiptoe", "creep", "work your way", "find your way", "steer",
                              "proceed forward", "trot", "lumber", "stride forward",
                              "head onward", "carry on walking", "keep heading", "walk ahead",
                              "go ahead", "set off", "start walking", "toddle", "potter",
                              "ramble", "breeze", "swagger", "hop", "nip", "pop")
MANNER = v2.MANNER + ("",) * 40 + (" gingerly", " leisurely", " purposefully", " promptly",
                                   " swiftly", " easily", " quickly", " directly", " a little",
                                   " along", " on", " a bit", " all the way", " straight on")
UNTIL = v2.UNTIL + ("until you come upon {x}", "until you're next to {x}", "until you find {x}",
                    "until you're level with {x}", "until you draw level with {x}",
                    "until you are beside {x}", "until you come across {x}",
                    "until you're right by {x}", "until you bump into {x}",
                    "till you get to {x}", "til you see {x}", "right up to {x}",
                    "over to {x}", "on towards {x}", "up towards {x}", "in the direction of {x}")
PASS_VERBS = v2.PASS_VERBS + ("walk beside", "move alongside", "continue by", "edge past",
                              "sweep past", "cruise past", "wander past", "amble past", "head by",
                              "stride past", "go on past", "walk on past", "carry on past",
                              "proceed past", "travel past", "stay beside", "track along",
                              "hug", "go round", "skim past")
TIGHT_PASS_VERBS = ("squeeze past", "brush past", "pass close to", "slip by", "squeeze by",
                    "pass right by", "graze past")  # said only where the gap is under 0.4 m
STOP_VERBS = v2.STOP_VERBS + ("stop", "wait", "halt", "stand", "stop", "wait") * 3 + ("come to rest", "hold your position", "freeze", "stay put",
                              "stand and wait", "rest", "linger", "stop moving", "stop and wait",
                              "bring yourself to a stop", "draw to a halt", "pull up",
                              "remain standing", "stand waiting", "wait quietly")
STOP_PREPS = v2.STOP_PREPS + ("by", "near", "next to", "beside", "at") * 3 + ("right beside", "up against", "in front of", "immediately beside",
                              "just in front of", "very near", "within reach of", "level with",
                              "at the foot of", "right in front of", "just next to", "close by")
STOP_STATEMENTS = ("you'll be done {p} {g}", "you will be finished {p} {g}",
                   "your journey ends {p} {g}", "the destination is {g}",
                   "that's your destination: {g}", "you've reached the end once you're {p} {g}",
                   "end your walk {p} {g}", "the endpoint is {p} {g}", "your final stop is {g}",
                   "you're all set once you reach {g}", "you should have arrived {p} {g}",
                   "this is where you stop, {p} {g}", "call it done {p} {g}",
                   "the finish is {p} {g}", "your stopping point is {p} {g}",
                   "{g} marks the end", "you're finished when you get to {g}",
                   "the target location is {p} {g}", "you will end {p} {g}",
                   "that'll be your goal, {g}", "wait there {p} {g}",
                   "{g} is where you should stop", "aim for {g} and stop there",
                   "look for {g}; that's the goal", "you are done once you reach {g}")
GOAL_SPOTS = v2.GOAL_SPOTS + ("the spot on the floor", "the open space", "the empty space",
                              "the clear spot", "the little space", "the gap", "the open area")
FILLERS = tuple(f for f in v2.FILLERS if f != "right, ") + ("",) * 200 + (
    "from here on, ", "continuing on, ", "once that's done, ", "having done that, ",
    "with that done, ", "when that's done, ", "following this, ", "moving along, ",
    "from this spot, ", "from that spot, ", "past that point, ", "beyond that, ",
    "further on, ", "further along, ", "a bit further, ", "later, ", "soon after, ",
    "shortly after, ", "right after that, ", "immediately after that, ", "straight after, ",
    "directly after that, ", "okay so ", "so then ", "alright so ", "now then, ", "well, ",
    "moving on, ", "from this point, ", "from that point on, ",
    "at this stage, ", "by now ", "lastly, ", "finally, ", "eventually ", "thereafter, ",
    "then, ", "next up, ", "the next step: ", "step two: ", "now that you're there, ",
    "good, ", "great, ", "perfect, ", "cool, ")
POLITE = v2.POLITE + ("",) * 150 + (
    "you're going to ", "you are going to ", "you'd want to ", "i'd like you to ",
    "i want you to ", "you'll need to ", "go on and ", "be careful to ", "remember to ",
    "don't forget to ", "kindly ", "now please ", "you may ", "you ought to ", "it's best to ",
    "just ", "simply ", "we need you to ", "your task is to ", "the plan is to ")
OPENERS = v2.OPENERS + ("",) * 70 + (
    "from your current position, ", "from where you are now, ", "from where you're standing, ",
    "beginning here, ", "to start off, ", "first thing, ", "starting here, ", "okay, first ",
    "at the start, ", "before anything else, ", "to get going, ", "straight away, ",
    "for starters, ", "first off, ", "to get started, ", "at first, ", "hi, ", "hello, ",
    "okay, ", "alright, ", "ready? ", "so, ")
ADVERB_PREFIX = v2.ADVERB_PREFIX + ("",) * 5 + ("quietly ", "calmly ", "then ", "finally ",
                                                "eventually ", "patiently ", "politely ")
HEDGES = v2.HEDGES + ("", "", "", "", "", "now ", "promptly ", "swiftly ", "straightaway ",
                      "at once ", "carefully ", "sharply ")
CLOSINGS = v2.CLOSINGS + ("",) * 200 + (
    "You'll be done.", "That's your destination.", "Your journey ends here.", "Mission complete.",
    "You've reached the end.", "Good job.", "Well done.", "That's the goal.",
    "That's the end of the route.", "You're all set.", "Nice work.", "That's it.",
    "Thanks.", "Thank you.", "You should have arrived.", "The walk ends there.",
    "That is your target.", "Stop there.", "Stay there.", "That's where the route finishes.",
    "You're at the finish.", "Journey complete.", "Great job.")
DISTANCE_APPROX = v2.DISTANCE_APPROX + ("about", "roughly", "around", "some") * 3 + ("more or less", "something like", "somewhere around",
                                        "a little over", "a little under", "a bit more than",
                                        "a bit less than", "not quite", "in the region of",
                                        "approx", "an estimated", "give or take", "about",
                                        "say", "probably", "possibly", "an approximate")
SHORT_DISTANCES = v2.SHORT_DISTANCES + ("a handful of steps", "a stride or two",
                                        "a couple of strides", "a few paces", "a tiny bit",
                                        "a little further", "just a bit more", "a few more steps",
                                        "one or two steps", "a small distance", "a touch further",
                                        "a smidge")
SIDES = ("on your {d}",) * 4 + ("on the {d}",) * 2 + ("on your {d}", "to your {d}", "on the {d}", "on your {d}-hand side", "at your {d}",
         "off to the {d}", "on the {d} side", "to the {d}", "on your {d} side", "{d} of you",
         "to your {d}-hand side", "over on your {d}")
CHAIN = (", then ", " and ", ", ", " then ") * 5 + (", then ", " and ", ", and then ", " and then ", ", ", " then ", ", after that ",
         " before you ", ", and ", "; ", ", next ", " and afterwards ", ", after which you ",
         "; then ", ", and next ", " and after that ", ", from there ", " and from there ",
         ", subsequently ", " and next ", ", and from there ", " then you ",
         ", following that ", " and now ", ", now ",
         " where you ")
STOP_JOIN = (" and ", ", then ", " and finally ", ", and finally ", " and then ", ", lastly ",
             " and at last ", ", and at the end ", " and to finish ", ", to finish, ",
             " and eventually ", ", and in the end ")
ONCE = ("once {s}, ", "when {s}, ", "after {s}, ", "as soon as {s}, ", "once {s} ", "when {s} ",
        "as {s}, ", "right after {s}, ", "the moment {s}, ", "as soon as {s} ", "when {s} then ",
        "by the time {s}, ", "now that {s}, ", "whenever {s}, ", "after {s} ", "if {s}, ")
ONCE_GERUND = ("after {s}, ", "upon {s}, ", "on {s}, ", "right after {s}, ", "just after {s}, ",
               "after {s} ", "soon after {s}, ", "directly after {s}, ", "immediately after {s}, ",
               "straight after {s}, ")
RESTATE = ("you should now be in {room}.", "you are now in {room}.", "this is {room}.",
           "you will be in {room}.", "now you're in {room}.", "you should be in {room} now.",
           "you'll find yourself in {room}.", "welcome to {room}.", "this should be {room}.",
           "you have now entered {room}.", "you're in {room} now.", "that's {room}.",
           "now you are in {room}.", "you should find yourself in {room}.")
