"""A third-party client of huddle's bus: eclipse-zenoh (Python) posts a dialogue to inferd,
reads a summary, queries the plan, then joins again late with an advanced subscriber (which
gets the current posterior at once), and prints what it saw as one JSON line.

usage: zenoh_client.py ENDPOINT MISSION DIALOGUE_FILE
"""
import json
import sys
import time

import zenoh
import zenoh.ext

endpoint, mission, dialogue = sys.argv[1], sys.argv[2], sys.argv[3]


def open_session():
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


session = open_session()

summaries = []
session.declare_subscriber(
    f"huddle/{mission}/posterior", lambda s: summaries.append(json.loads(s.payload.to_string()))
)
time.sleep(0.5)
lines = [l for l in open(dialogue).read().splitlines() if l.strip() and not l.lstrip().startswith("#")]
for line in lines:
    # The paper's notation as plain text, labels and all.
    session.put(f"huddle/{mission}/utterance", line)
    time.sleep(0.1)
# And one message as JSON, with an id.
session.put(
    f"huddle/{mission}/utterance",
    json.dumps({"id": "py-json", "speaker": "python", "utterance": [["ST(rm,C)"], ["ST(bm,F)"]]}),
)
lines.append("json")

deadline = time.time() + 30
while time.time() < deadline and not any(s["utterances"] == len(lines) for s in summaries):
    time.sleep(0.1)
last = next((s for s in reversed(summaries) if s["utterances"] == len(lines)), None)

queried = None
for reply in session.get(f"huddle/{mission}/plan"):
    if reply.ok is not None:
        queried = json.loads(reply.ok.payload.to_string())
session.close()

# A dashboard that joins after all that: an advanced subscriber asks the daemon's publisher for
# its latest posterior, and is told of any summary it misses from now on.
late = open_session()
caught_up, missed = [], []
sub = zenoh.ext.declare_advanced_subscriber(
    late,
    f"huddle/{mission}/posterior",
    lambda s: caught_up.append(json.loads(s.payload.to_string())),
    history=zenoh.ext.HistoryConfig(detect_late_publishers=True),
    recovery=zenoh.ext.RecoveryConfig(heartbeat=True),
    subscriber_detection=True,
)
sub.sample_miss_listener(lambda m: missed.append(m.nb))
deadline = time.time() + 10
while time.time() < deadline and not caught_up:
    time.sleep(0.05)
late.close()

print(json.dumps({
    "sent": len(lines),
    "summaries": len(summaries),
    "last_utterances": last["utterances"] if last else None,
    "plan": last["plan"] if last else None,
    "queried_utterances": queried["utterances"] if queried else None,
    "queried_mission": queried["mission"] if queried else None,
    "late_joiner_utterances": caught_up[0]["utterances"] if caught_up else None,
    "late_joiner_missed": sum(missed),
}))
