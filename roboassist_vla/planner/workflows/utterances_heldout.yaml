# Hand-written surgeon utterances with the reading each must get: the utterance-reader benchmark.
#
# Written by hand, independently of the paraphrase generator (planner/utterance_generator.py), so
# it measures how the reader handles wording it was not built from. Each item:
#   p: procedure id of procedures.yaml       t: the utterance as speech recognition returns it
#   e: expected reading per node (a = affirms, n = contradicts); nodes not listed: no reading
#   c: category (confirm, paraphrase, next_action, negation, progress, question, hedge,
#      correction, topicless, multi, unrelated)
#   f: the node in focus (the one the surgeon was last talking about), for utterances naming none
# ``split`` is not stored: items are split into dev / held-out by a hash of their text
# (roboassist_vla.eval.planner_utterances.split_of), and only dev items were looked at while the
# reader's rules were written.
format_version: 1
items:
  # --- minor_excision: field_prepared ---------------------------------------------------------
  - {p: minor_excision, t: "The field is ready.", e: {field_prepared: a}, c: confirm}
  - {p: minor_excision, t: "okay the field's draped", e: {field_prepared: a}, c: paraphrase}
  - {p: minor_excision, t: "Draping is finished, field prepared", e: {field_prepared: a}, c: paraphrase}
  - {p: minor_excision, t: "we are ready to disinfect now", e: {field_prepared: a}, c: next_action}
  - {p: minor_excision, t: "alright, let's disinfect", e: {field_prepared: a}, c: next_action}
  - {p: minor_excision, t: "drapes are on, good to go", e: {field_prepared: a}, c: paraphrase}
  - {p: minor_excision, t: "the field isn't ready", e: {field_prepared: n}, c: negation}
  - {p: minor_excision, t: "not draped yet", e: {field_prepared: n}, c: negation}
  - {p: minor_excision, t: "hold on, the drapes are not on yet", e: {field_prepared: n}, c: negation}
  - {p: minor_excision, t: "I'm still draping", e: {field_prepared: n}, c: progress}
  - {p: minor_excision, t: "is the field ready?", e: {}, c: question}
  - {p: minor_excision, t: "are we ready to disinfect", e: {}, c: question}
  - {p: minor_excision, t: "the field is probably ready", e: {}, c: hedge}
  - {p: minor_excision, t: "I think the field is prepared", e: {}, c: hedge}
  - {p: minor_excision, t: "field is ready, no wait, one more drape", e: {field_prepared: n}, c: correction}
  - {p: minor_excision, t: "the field should be ready in a moment", e: {field_prepared: n}, c: hedge}
  - {p: minor_excision, t: "almost done draping", e: {field_prepared: n}, c: progress}
  # --- minor_excision: disinfection_completed -------------------------------------------------
  - {p: minor_excision, t: "Disinfection completed.", e: {disinfection_completed: a}, c: confirm}
  - {p: minor_excision, t: "I've finished disinfecting", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "disinfection's done", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "the site is disinfected", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "we're through with the disinfection", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "ok disinfection complete, go ahead", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "done with the antiseptic, the skin is disinfected", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "disinfection finished, no problems", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "nothing left to disinfect", e: {disinfection_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "disinfection is not done", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "disinfection is not finished yet", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "I haven't finished disinfecting", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "the disinfection isn't complete", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "we never completed the disinfection", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "I don't think the disinfection is done", e: {disinfection_completed: n}, c: negation}
  - {p: minor_excision, t: "still disinfecting", e: {disinfection_completed: n}, c: progress}
  - {p: minor_excision, t: "I'm still working on the disinfection", e: {disinfection_completed: n}, c: progress}
  - {p: minor_excision, t: "disinfection is in progress", e: {disinfection_completed: n}, c: progress}
  - {p: minor_excision, t: "give me a minute, still putting on antiseptic", e: {disinfection_completed: n}, c: progress}
  - {p: minor_excision, t: "nearly done disinfecting", e: {disinfection_completed: n}, c: progress}
  - {p: minor_excision, t: "is the disinfection completed?", e: {}, c: question}
  - {p: minor_excision, t: "is the disinfection completed", e: {}, c: question}
  - {p: minor_excision, t: "did I finish the disinfection", e: {}, c: question}
  - {p: minor_excision, t: "has the disinfection been done?", e: {}, c: question}
  - {p: minor_excision, t: "disinfection done?", e: {}, c: question}
  - {p: minor_excision, t: "can you confirm whether disinfection is complete", e: {}, c: question}
  - {p: minor_excision, t: "isn't the disinfection done yet?", e: {}, c: question}
  - {p: minor_excision, t: "maybe the disinfection is done", e: {}, c: hedge}
  - {p: minor_excision, t: "disinfection should be done by now", e: {}, c: hedge}
  - {p: minor_excision, t: "looks like the disinfection is complete", e: {}, c: hedge}
  - {p: minor_excision, t: "disinfection will be done in a minute", e: {disinfection_completed: n}, c: hedge}
  - {p: minor_excision, t: "disinfection is done, actually no, not yet", e: {disinfection_completed: n}, c: correction}
  - {p: minor_excision, t: "disinfection completed... sorry, still disinfecting", e: {disinfection_completed: n}, c: correction}
  - {p: minor_excision, t: "disinfection is not done, oh wait, yes it is done", e: {disinfection_completed: a}, c: correction}
  - {p: minor_excision, t: "scratch that, the disinfection isn't finished", e: {disinfection_completed: n}, c: correction}
  - {p: minor_excision, t: "not finished yet", f: disinfection_completed, e: {disinfection_completed: n}, c: topicless}
  - {p: minor_excision, t: "no, not yet", f: disinfection_completed, e: {disinfection_completed: n}, c: topicless}
  - {p: minor_excision, t: "wait, I'm not done", f: disinfection_completed, e: {disinfection_completed: n}, c: topicless}
  - {p: minor_excision, t: "all done", f: disinfection_completed, e: {}, c: topicless}
  - {p: minor_excision, t: "finished?", f: disinfection_completed, e: {}, c: topicless}
  - {p: minor_excision, t: "ready to cut", e: {disinfection_completed: a}, c: next_action}
  - {p: minor_excision, t: "let's start the excision", e: {disinfection_completed: a}, c: next_action}
  - {p: minor_excision, t: "disinfection done, let's excise", e: {disinfection_completed: a}, c: multi}
  # --- minor_excision: excision_completed ------------------------------------------------------
  - {p: minor_excision, t: "Excision completed", e: {excision_completed: a}, c: confirm}
  - {p: minor_excision, t: "the lesion is out", e: {excision_completed: a}, c: confirm}
  - {p: minor_excision, t: "lesion removed, we can close", e: {excision_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "I've excised the lesion", e: {excision_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "the excision is finished", e: {excision_completed: a}, c: paraphrase}
  - {p: minor_excision, t: "ready for closure", e: {excision_completed: a}, c: next_action}
  - {p: minor_excision, t: "the lesion is not out yet", e: {excision_completed: n}, c: negation}
  - {p: minor_excision, t: "excision isn't done", e: {excision_completed: n}, c: negation}
  - {p: minor_excision, t: "still cutting, the excision is ongoing", e: {excision_completed: n}, c: progress}
  - {p: minor_excision, t: "is the lesion out?", e: {}, c: question}
  - {p: minor_excision, t: "are we ready to close", e: {}, c: question}
  - {p: minor_excision, t: "the lesion is probably out", e: {}, c: hedge}
  - {p: minor_excision, t: "lesion is out, no, hold on, not quite", e: {excision_completed: n}, c: correction}
  - {p: minor_excision, t: "the field is ready but disinfection isn't done", e: {field_prepared: a, disinfection_completed: n}, c: multi}
  - {p: minor_excision, t: "disinfection is finished and the lesion is not out", e: {disinfection_completed: a, excision_completed: n}, c: multi}
  - {p: minor_excision, t: "can you pass me the gauze please", e: {}, c: unrelated}
  - {p: minor_excision, t: "the patient is comfortable", e: {}, c: unrelated}
  - {p: minor_excision, t: "careful with the bottle", e: {}, c: unrelated}
  - {p: minor_excision, t: "I need the instrument next", e: {}, c: unrelated}
  - {p: minor_excision, t: "thanks", e: {}, c: unrelated}
  # --- wound_dressing: wound_assessed ------------------------------------------------------------
  - {p: wound_dressing, t: "wound assessed", e: {wound_assessed: a}, c: confirm}
  - {p: wound_dressing, t: "I've inspected the wound", e: {wound_assessed: a}, c: paraphrase}
  - {p: wound_dressing, t: "the assessment is done", e: {wound_assessed: a}, c: paraphrase}
  - {p: wound_dressing, t: "ok let's irrigate", e: {wound_assessed: a}, c: next_action}
  - {p: wound_dressing, t: "ready to irrigate the wound", e: {wound_assessed: a}, c: next_action}
  - {p: wound_dressing, t: "we can start irrigating", e: {wound_assessed: a}, c: next_action}
  - {p: wound_dressing, t: "wait, not yet", f: wound_assessed, e: {wound_assessed: n}, c: topicless}
  - {p: wound_dressing, t: "still assessing", e: {wound_assessed: n}, c: progress}
  - {p: wound_dressing, t: "I haven't finished looking at the wound", e: {wound_assessed: n}, c: negation}
  - {p: wound_dressing, t: "the wound hasn't been assessed", e: {wound_assessed: n}, c: negation}
  - {p: wound_dressing, t: "shall we irrigate?", e: {}, c: question}
  - {p: wound_dressing, t: "is the wound assessed", e: {}, c: question}
  - {p: wound_dressing, t: "I guess we can irrigate", e: {}, c: hedge}
  - {p: wound_dressing, t: "wound assessed, hmm, no, let me look again", e: {wound_assessed: n}, c: correction}
  # --- wound_dressing: irrigation_completed -----------------------------------------------------
  - {p: wound_dressing, t: "Irrigation completed.", e: {irrigation_completed: a}, c: confirm}
  - {p: wound_dressing, t: "done irrigating", e: {irrigation_completed: a}, c: confirm}
  - {p: wound_dressing, t: "I'm finished with the irrigation", e: {irrigation_completed: a}, c: paraphrase}
  - {p: wound_dressing, t: "the wound is irrigated", e: {irrigation_completed: a}, c: paraphrase}
  - {p: wound_dressing, t: "flushing's done, irrigation complete", e: {irrigation_completed: a}, c: paraphrase}
  - {p: wound_dressing, t: "no more irrigation needed", e: {irrigation_completed: a}, c: paraphrase}
  - {p: wound_dressing, t: "ready to dress the wound", e: {irrigation_completed: a}, c: next_action}
  - {p: wound_dressing, t: "irrigation is not done", e: {irrigation_completed: n}, c: negation}
  - {p: wound_dressing, t: "the irrigation isn't finished", e: {irrigation_completed: n}, c: negation}
  - {p: wound_dressing, t: "I'm not through irrigating", e: {irrigation_completed: n}, c: negation}
  - {p: wound_dressing, t: "still irrigating", e: {irrigation_completed: n}, c: progress}
  - {p: wound_dressing, t: "need a bit more irrigation", e: {irrigation_completed: n}, c: progress}
  - {p: wound_dressing, t: "is the irrigation done?", e: {}, c: question}
  - {p: wound_dressing, t: "did we finish irrigating", e: {}, c: question}
  - {p: wound_dressing, t: "have I irrigated enough", e: {}, c: question}
  - {p: wound_dressing, t: "irrigation is probably complete", e: {}, c: hedge}
  - {p: wound_dressing, t: "I believe the irrigation is done", e: {}, c: hedge}
  - {p: wound_dressing, t: "irrigation is almost complete", e: {irrigation_completed: n}, c: progress}
  - {p: wound_dressing, t: "irrigation done. Actually no, one more flush", e: {irrigation_completed: n}, c: correction}
  - {p: wound_dressing, t: "irrigation's done but the dressing isn't on yet", e: {irrigation_completed: a, dressing_applied: n}, c: multi}
  # --- wound_dressing: dressing_applied ---------------------------------------------------------
  - {p: wound_dressing, t: "dressing is on", e: {dressing_applied: a}, c: confirm}
  - {p: wound_dressing, t: "the dressing has been applied", e: {dressing_applied: a}, c: paraphrase}
  - {p: wound_dressing, t: "I've put the dressing on", e: {dressing_applied: a}, c: paraphrase}
  - {p: wound_dressing, t: "dressing's in place, you can collect the items", e: {dressing_applied: a}, c: paraphrase}
  - {p: wound_dressing, t: "the dressing is not on", e: {dressing_applied: n}, c: negation}
  - {p: wound_dressing, t: "I haven't applied the dressing yet", e: {dressing_applied: n}, c: negation}
  - {p: wound_dressing, t: "still dressing the wound", e: {dressing_applied: n}, c: progress}
  - {p: wound_dressing, t: "is the dressing on?", e: {}, c: question}
  - {p: wound_dressing, t: "the dressing should be on soon", e: {dressing_applied: n}, c: hedge}
  - {p: wound_dressing, t: "hand me the syringe", e: {}, c: unrelated}
  - {p: wound_dressing, t: "the saline is warm", e: {}, c: unrelated}
  # --- laceration_repair: site_exposed ------------------------------------------------------------
  - {p: laceration_repair, t: "site is exposed", e: {site_exposed: a}, c: confirm}
  - {p: laceration_repair, t: "the laceration is exposed now", e: {site_exposed: a}, c: paraphrase}
  - {p: laceration_repair, t: "exposure done", e: {site_exposed: a}, c: paraphrase}
  - {p: laceration_repair, t: "ready for disinfection", e: {site_exposed: a}, c: next_action}
  - {p: laceration_repair, t: "let's disinfect the laceration", e: {site_exposed: a}, c: next_action}
  - {p: laceration_repair, t: "the site is not exposed", e: {site_exposed: n}, c: negation}
  - {p: laceration_repair, t: "I can't see the laceration yet", e: {site_exposed: n}, c: negation}
  - {p: laceration_repair, t: "still exposing the wound edges", e: {site_exposed: n}, c: progress}
  - {p: laceration_repair, t: "is the site exposed", e: {}, c: question}
  - {p: laceration_repair, t: "are we ready for disinfection?", e: {}, c: question}
  - {p: laceration_repair, t: "the site is probably exposed enough", e: {}, c: hedge}
  # --- laceration_repair: disinfection_completed -----------------------------------------------------
  - {p: laceration_repair, t: "disinfection is done", e: {disinfection_completed: a}, c: confirm}
  - {p: laceration_repair, t: "I'm done disinfecting around the laceration", e: {disinfection_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "the area is disinfected", e: {disinfection_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "disinfection has been completed", e: {disinfection_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "we finished the disinfection", e: {disinfection_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "ready to numb it", e: {disinfection_completed: a}, c: next_action}
  - {p: laceration_repair, t: "let's inject the anesthetic", e: {disinfection_completed: a}, c: next_action}
  - {p: laceration_repair, t: "disinfection not finished", e: {disinfection_completed: n}, c: negation}
  - {p: laceration_repair, t: "the disinfection is incomplete", e: {disinfection_completed: n}, c: negation}
  - {p: laceration_repair, t: "I have not disinfected it yet", e: {disinfection_completed: n}, c: negation}
  - {p: laceration_repair, t: "still disinfecting the edges", e: {disinfection_completed: n}, c: progress}
  - {p: laceration_repair, t: "disinfection almost done", e: {disinfection_completed: n}, c: progress}
  - {p: laceration_repair, t: "have we disinfected?", e: {}, c: question}
  - {p: laceration_repair, t: "is disinfection complete?", e: {}, c: question}
  - {p: laceration_repair, t: "was the disinfection finished", e: {}, c: question}
  - {p: laceration_repair, t: "disinfection is done, I hope", e: {}, c: hedge}
  - {p: laceration_repair, t: "the disinfection seems finished", e: {}, c: hedge}
  - {p: laceration_repair, t: "disinfection done, oh no wait, I missed a spot", e: {disinfection_completed: n}, c: correction}
  - {p: laceration_repair, t: "not yet", f: disinfection_completed, e: {disinfection_completed: n}, c: topicless}
  - {p: laceration_repair, t: "hold on, I'm not finished", f: disinfection_completed, e: {disinfection_completed: n}, c: topicless}
  - {p: laceration_repair, t: "done", f: disinfection_completed, e: {}, c: topicless}
  # --- laceration_repair: anesthesia_effective -------------------------------------------------------
  - {p: laceration_repair, t: "anesthesia is working", e: {anesthesia_effective: a}, c: confirm}
  - {p: laceration_repair, t: "it's numb", e: {anesthesia_effective: a}, c: confirm}
  - {p: laceration_repair, t: "the area is numb now", e: {anesthesia_effective: a}, c: paraphrase}
  - {p: laceration_repair, t: "the local has kicked in", e: {anesthesia_effective: a}, c: paraphrase}
  - {p: laceration_repair, t: "the anaesthetic is effective", e: {anesthesia_effective: a}, c: paraphrase}
  - {p: laceration_repair, t: "patient can't feel anything anymore", e: {anesthesia_effective: a}, c: paraphrase}
  - {p: laceration_repair, t: "ready to suture", e: {anesthesia_effective: a}, c: next_action}
  - {p: laceration_repair, t: "let's start suturing", e: {anesthesia_effective: a}, c: next_action}
  - {p: laceration_repair, t: "not numb yet", e: {anesthesia_effective: n}, c: negation}
  - {p: laceration_repair, t: "she still feels it", e: {anesthesia_effective: n}, c: progress}
  - {p: laceration_repair, t: "the anesthesia isn't working yet", e: {anesthesia_effective: n}, c: negation}
  - {p: laceration_repair, t: "the local hasn't taken effect", e: {anesthesia_effective: n}, c: negation}
  - {p: laceration_repair, t: "is it numb?", e: {}, c: question}
  - {p: laceration_repair, t: "can you feel this", e: {}, c: question}
  - {p: laceration_repair, t: "is the anesthesia working", e: {}, c: question}
  - {p: laceration_repair, t: "should be numb by now", e: {}, c: hedge}
  - {p: laceration_repair, t: "the anesthesia might be working", e: {}, c: hedge}
  - {p: laceration_repair, t: "it's numb, wait, no, she still feels it", e: {anesthesia_effective: n}, c: correction}
  # --- laceration_repair: suturing_completed -----------------------------------------------------------
  - {p: laceration_repair, t: "suturing completed", e: {suturing_completed: a}, c: confirm}
  - {p: laceration_repair, t: "last stitch", e: {suturing_completed: a}, c: confirm}
  - {p: laceration_repair, t: "that was the last stitch, we're done suturing", e: {suturing_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "the laceration is closed", e: {suturing_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "sutures are in", e: {suturing_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "I'm finished suturing", e: {suturing_completed: a}, c: paraphrase}
  - {p: laceration_repair, t: "not finished suturing", e: {suturing_completed: n}, c: negation}
  - {p: laceration_repair, t: "one more stitch", e: {suturing_completed: n}, c: progress}
  - {p: laceration_repair, t: "still suturing", e: {suturing_completed: n}, c: progress}
  - {p: laceration_repair, t: "the suturing isn't done", e: {suturing_completed: n}, c: negation}
  - {p: laceration_repair, t: "a couple more stitches to go", e: {suturing_completed: n}, c: progress}
  - {p: laceration_repair, t: "is the suturing done?", e: {}, c: question}
  - {p: laceration_repair, t: "was that the last stitch", e: {}, c: question}
  - {p: laceration_repair, t: "probably the last stitch", e: {}, c: hedge}
  - {p: laceration_repair, t: "suturing done. no, hang on, one more stitch", e: {suturing_completed: n}, c: correction}
  - {p: laceration_repair, t: "anesthesia is working but suturing isn't finished", e: {anesthesia_effective: a, suturing_completed: n}, c: multi}
  - {p: laceration_repair, t: "pass the instrument", e: {}, c: unrelated}
  - {p: laceration_repair, t: "good, keep the drape away from the field", e: {}, c: unrelated}
  - {p: laceration_repair, t: "the gauze is wet", e: {}, c: unrelated}
