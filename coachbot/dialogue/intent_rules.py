"""The rules behind :class:`~coachbot.dialogue.intents.Parser`: chat spellings, question words, and
one regular expression per intent, tried in order over the canonical text (lower case, no
apostrophes: "didnt", "whats" -> "what is").

Order matters: the specific questions come before ``why`` ("why not ..." is ``why_not``, "why
didn't you ..." is ``why_didnt_you``), and the Hayes-Shah policy queries before ``what_if``
("what do you do if ..." asks about the policy, "what if I ..." about a hypothetical).
"""

from __future__ import annotations

import re

#: Chat spellings and contractions (after apostrophes are dropped) -> canonical words.
SLANG: dict[str, str] = {
    "u": "you", "ya": "you", "yu": "you", "r": "are", "ur": "your", "wat": "what", "wht": "what", "wut": "what",
    "waht": "what", "whta": "what", "wha": "what", "whn": "when", "wen": "when", "wher": "where", "whr": "where",
    "whe": "where", "wy": "why", "whyy": "why", "whyyy": "why", "y": "y", "thru": "through", "tru": "through",
    "whats": "what is", "wats": "what is", "wheres": "where is", "whens": "when is", "hows": "how is",
    "whatll": "what will", "whatd": "what would", "youre": "you are", "theyre": "they are", "im": "i am",
    "itll": "it will", "id": "i would", "youd": "you would", "theyd": "they would", "shes": "she is",
    "hes": "he is", "cuz": "because", "coz": "because", "pls": "please", "plz": "please", "abt": "about",
    "wud": "would", "wd": "would", "cud": "could", "shud": "should", "shld": "should", "dnt": "dont",
    "didn": "didnt", "didint": "didnt", "dint": "didnt", "didnot": "didnt", "doesn": "doesnt", "dunno": "dont know",
    "rn": "right now", "atm": "at the moment", "k": "ok", "kk": "ok", "yea": "yeah", "ye": "yes", "yess": "yes",
    "yup": "yes", "yep": "yes", "nah": "no", "nop": "no", "nope": "no", "noo": "no", "thx": "thanks",
    "evac": "evacuee", "hapen": "happen", "hapens": "happens", "hapened": "happened",
}
#: Question and command words the typo corrector may correct towards.
KEYWORDS: tuple[str, ...] = (
    "what", "when", "where", "why", "happens", "happen", "happened", "would", "didnt", "doesnt", "wouldnt",
    "through", "going", "repeat", "again", "help", "quit", "instead", "explain", "evacuee", "exit", "door",
    "about", "should", "could", "there", "usually", "pardon", "position", "location", "suppose", "warn",
    "wrong", "rather", "reason", "policy", "thanks", "details", "rules",
)  # Only words unlikely to be another real word's neighbour: "safer" would turn "safe" into it.

#: Real words one letter away from a keyword, never corrected towards it ("thank" is not "thanks",
#: "than" not "thank").
KEEP: frozenset[str] = frozenset({"thank", "than", "then", "rule", "detail"})

_SUBJ = (r"(you|the evacuee|evacuee|they|he|she|it|the robot|robot|the agent|agent|the person|i|we|them|your agent"
         r"|the coach|coach|the drone|drone|the player)")
_DO = r"(do|does|would|will|did|should|could|must|can)"
_NEG = r"(didnt|did not|havent|have not|hasnt|has not|wasnt|werent|weren t|never)"

RULES: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("quit", re.compile(r"^(please )?(quit|exit|bye|bye bye|goodbye|good bye|q|stop the session|end( the)? session"
                        r"|i want to (quit|stop|leave)|im done|i am done|lets stop|stop( now)?|close|leave|ciao|cya"
                        r"|see you|see ya|later|exit the game|quit the game|end( it)?)( please| now| thanks)?$")),
    ("help", re.compile(r"^(help|h|what can i (say|ask|do|type)|commands|options|menu|instructions|how does this work"
                        r"|what are my options|what do i (type|say|do)|i need help|can you help|how do i (play|use)"
                        r"|what can you (do|answer|tell me)|what questions)\b|\bhelp( me)?( please)?$")),
    ("repeat", re.compile(r"^(repeat|again|say (that|it) again|pardon|come again|what did you (just )?say|sorry what"
                          r"|once more|one more time|huh|what was that|say again|can you repeat|could you repeat"
                          r"|please repeat|i missed that|i didnt (catch|get|hear) (that|it)|what did you tell)\b")),
    ("thanks", re.compile(r"^((ok|okay|great|cool|nice|awesome|perfect|got it|good|brilliant|lovely) )?"
                          r"(thanks|thank you|thankyou|thank u|thx|ty|cheers|ta|many thanks|much appreciated"
                          r"|appreciated|that helps|that helped)( (a lot|so much|very much|again|mate|coach))?$")),
    ("details", re.compile(r"^(details?|more details?|in detail|in numbers|numbers( please)?|the numbers|figures"
                           r"|(give|show|tell) me (the |more |your |some )?(details?|numbers|figures|maths?|working)"
                           r"|(any|some|more|the) (details?|numbers|figures)"
                           r"|how (do|did|can|would) you know|how sure are you|how certain are you"
                           r"|how (did|do) you (work|figure|calculate|compute|get|come to|reach|decide)"
                           r"|(can|could|would) you show (me )?(your|the|me) (working|work|numbers|maths?|details?)"
                           r"|show (your|the) (working|work|numbers|maths?)|what (are|were) the (numbers|figures)"
                           r"|(go|going) into (more )?detail|explain in detail|elaborate|be more specific"
                           r"|whats? the (maths?|evidence|data)|what is the (maths?|evidence|data))\b")),
    ("rules", re.compile(r"^(what are|what is|tell me|explain|remind me of|give me|show me|state|say) (the |your )?"
                         r"(rules?|goal|aim|objective|point|object)( of (this|the) (game|task|puzzle|board))?\b"
                         r"|^(rules|the rules|game rules)$|^how do (the )?rules work\b")),
    ("guess", re.compile(r"^(what do(es)? (you think |you reckon |you believe )?(i|the player|they|he|she|the agent|it)"
                         r" know|what am i missing|which (rules?|rewards?|factors?) do you think (i|the player|they"
                         r"|the agent) (dont|do not|doesnt|does not|dont yet) know|your guess|whats your guess)\b")),
    ("where_goal", re.compile(r"^where (is|are|might|could|would|do you think|do you reckon|would you say|should)"
                              r"( be)? (the )?(mines?|treasures?|bombs?|target|gold|chest)\b")),
    ("meaning", re.compile(r"^what (does|do|is|are|did) (the |this |that |a |an |those |these )?((?!you\b|i\b)\w+ ){0,3}"
                           r"(mean|means|stand for|stands for|represent|represents|signify|signifies|indicate)\b"
                           r"|^what (is|are) (the |this |that |those |these )?(symbols?|signs?|marks?|icons?|characters?"
                           r"|letters?|legend)\b")),
    ("why_didnt_you", re.compile(rf"^((why|how come|y) ({_NEG} {_SUBJ}|{_SUBJ} {_NEG}|did {_SUBJ} not)"
                                 rf"|what stopped {_SUBJ}|what kept {_SUBJ} from)\b")),
    ("why_not", re.compile(rf"^((why|how come|y) not\b|(why|how come) (dont|doesnt|wont|wouldnt|shouldnt|cant|couldnt"
                           rf"|not) {_SUBJ}\b|(what|how) about\b|what is wrong with\b|whats wrong with\b"
                           rf"|(isnt|wouldnt|is|would|isn t) .*\b(be )?(better|safer|quicker|faster|shorter|closer)\b"
                           rf"|why .*\b(instead of|rather than|and not|over|but not)\b"
                           rf"|(whats|what is) the problem with\b|why (wouldnt|shouldnt|cant) .* (go|use|take))")),
    ("what_do_you_do_when", re.compile(
        rf"^(so )?what {_DO} {_SUBJ} (usually |normally |typically |generally |actually )?(do|does|doing)\b"
        rf"|^(so )?what (is|are) (your|their|the evacuees|his|her|its) (policy|plan|move|action|strategy|rule)s? "
        rf"(when|if|in|at|for|whenever)\b"
        rf"|^how {_DO} {_SUBJ} (act|behave|move|react|respond|decide)\b"
        rf"|^(what|which) (way|direction|action|move) {_DO} {_SUBJ} (take|go|choose|pick|make)\b")),
    ("when_do_you", re.compile(
        rf"^(when|in (what|which) (situations?|states?|cases?|places?|cells?|circumstances)|under what (conditions|"
        rf"circumstances)|where|at what point|in what case) {_DO} {_SUBJ}\b(?! (are|is) )"
        rf"|^when (is|are) {_SUBJ} (going|heading|gonna)\b"
        rf"|^(in )?which (states?|cells?|places?|situations?|rooms?) (make|makes|lead|leads) {_SUBJ}\b")),
    ("what_if", re.compile(
        r"^(so |and |but |ok |okay )?(what|how) (happens|would happen|will happen|happened|if|would it go|would go"
        r"|will go)\b|^(suppose|supposing|imagine|say|if|assume|hypothetically|and if|but if)\b"
        r"|^(what|how) (would|will|could) (it|things) (be|go|look)\b|^(is it|would it be|will it be) "
        r"(safe|ok|okay|fine|dangerous|risky|better|worse) to\b|^what would (happen|be)\b"
        r"|^(could|can|should|shall) (i|we|they|he|she|the evacuee) (go|take|use|head|run|walk|try|escape)\b"
        r"|^what (are|would be) the (odds|chances|risks?) (if|of)\b")),
    ("where_are_you", re.compile(
        rf"^(so )?where (are|is|am|were|r|s|re) {_SUBJ}\b|^where (now|to now)$"
        r"|\b(your|their|the evacuees|his|her|my|its|current) (location|position|whereabouts)\b"
        r"|^(location|position|status|whereabouts)\b|^where (is|are) (everyone|everybody)\b"
        r"|^(have|has) (they|he|she|the evacuee|you) (got out|escaped|left)\b|^(are|is) (they|you|he|she|the evacuee)"
        r" (out|safe|still inside|inside)\b|^where (abouts|at)\b|^which (room|region|place) (are|is) ")),
    ("why", re.compile(
        r"^(why|how come|what for|explain( (that|yourself|why|it|please|this))?$|reason|y$|y though|why though"
        r"|whats the reason|what is the reason|what makes you (say|think)|how so|justify|what do you mean"
        r"|what was that (about|for)|why did you|why do you|why would|why is|because of what|on what (grounds|basis)"
        r"|care to explain|can you explain|could you explain|please explain|whats that about"
        r"|what is that about|really$|what for|and why)\b")),
    ("yes", re.compile(r"^(yes|y|yeah|yep|sure|ok|okay|correct|right|yes please|absolutely|of course|definitely"
                       r"|affirmative|indeed|exactly|thats right|that is right|true|i think so|sounds good|go ahead"
                       r"|yes it is|yes it was|yeah sure|sure thing|ok sure|yes yes|uh huh|mhm|aye|yes sir)"
                       r"( please| thanks| thank you)?$")),
    ("no", re.compile(r"^(no|n|nope|nah|wrong|not really|no thanks|no thank you|negative|definitely not|of course not"
                      r"|not at all|false|i dont think so|no way|nothing|neither|none|that is wrong|thats wrong"
                      r"|no it is not|no it isnt|no it wasnt|not that|never)( thanks| thank you)?$")),
)

#: "row 3 column 4", "row 3, col 4", "(3, 4)", "cell 3 4".
CELL_PATTERNS = (
    re.compile(r"row\s*(\d+)\s*,?\s*(?:and\s+)?col(?:umn)?\s*(\d+)"),
    re.compile(r"\(\s*(\d+)\s*,\s*(\d+)\s*\)"),
    re.compile(r"\bcell\s+(\d+)\s*[, ]\s*(\d+)"),
)

_ALT_CUT = re.compile(r"\b(instead of|rather than|and not|but not|over|because|since)\b")


def alternative_span(canon: str) -> str:
    """The words naming the alternative in a why-not question.

    "why not X instead of Y" and "what about X" name X; "why Y and not X" / "why Y over X" name X.

    Example:
        >>> alternative_span("why the back door and not the front door"), alternative_span("why not north instead")
        ('the front door', 'north instead')
    """
    m = re.match(r"^(why|how come|y) not (.*)$|^(what|how) about (.*)$|^(whats|what is) (wrong|the problem) with (.*)$",
                 canon)
    if m:
        rest = next(g for g in (m.group(2), m.group(4), m.group(7)) if g is not None)
        return _ALT_CUT.split(rest)[0].strip() or rest
    m = re.search(r"\b(instead of|rather than|and not|but not|over)\b (.*)$", canon)
    if m:
        return m.group(2)
    return canon


def condition_span(canon: str) -> str:
    """The words after "when / if / in" in a what-do-you-do-when question ("... when you're in the kitchen").

    Example:
        >>> condition_span("what do you do when you are in the kitchen")
        'you are in the kitchen'
    """
    m = re.search(r"\b(when|if|in|at|whenever|once|near|by)\b (.*)$", canon)
    return m.group(2) if m else canon
