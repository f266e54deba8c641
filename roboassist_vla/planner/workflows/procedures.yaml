# Workflow knowledge: surgical procedures as stages, human-process nodes and assistance needs.
#
# Read by roboassist_vla.planner.workflow_knowledge (the task-level agent) and by the surgeon
# simulators (symbolic: roboassist_vla.planner.symbolic_episode; physical: roboassist_vla.sim).
#
# Format (format_version: 1)
#   procedures: list of procedures, each
#     id:        unique identifier (snake_case)
#     title:     human-readable name
#     stages:    ordered list; the surgeon performs them one after the other. Each stage has
#       id:           unique within the procedure
#       description:  what the surgeon does in it
#       duration_s:   [min, max] seconds the surgeon needs for the stage (simulators draw
#                     uniformly; the agent predicts completion after the mean)
#       completion:   the human-process node u_i that closes the stage
#         node:             node id (unique within the procedure); gates refer to it
#         description:      η_i, the human state the node stands for
#         entities:         objects/body parts the node is about (free text list)
#         channels:         admissible evidence channels for τ_i: any of [voice, visual]
#                           (an explicit human confirmation is always admissible)
#         voice_confirm:    phrases whose utterance affirms the node (lower-case substrings)
#         voice_contradict: phrases whose utterance contradicts it; matched before voice_confirm
#         visual_event:     label the visual event detector emits for it
#         voice_topics:     (optional) word stems naming the node's activity or state; the
#                           utterance reader attributes a clause to the node through them
#         voice_subject:    (optional) the noun the paraphrase generator speaks about
#         voice_states:     (optional) node-specific completion predicates ("numb", "in place")
#         voice_inverse:    (optional) stems whose negation affirms the node ("can't feel")
#         voice_next:       (optional) stems of the next action ("ready to close"); default:
#                           the next stage's voice_topics
#       needs:        assistance needs, in the required delivery order (the order runs across
#                     stages: all needs of stage k come before those of stage k+1)
#         object:    one of bottle, blue_capped_cup, surgical_instrument, syringe, gauze,
#                    surgical_drape, aluminum_box (each object at most once per procedure)
#         mode:      handover (into the surgeon's hand at the operating table) or
#                    place (staged on a free handover-table slot)
#         gated_by:  node ids (this stage's or earlier stages') whose confirmation the delivery
#                    waits for; [] marks a preparatory delivery that needs no human readiness
#         source:    sterile_table (default) or a handover-table slot where the object starts
format_version: 1
procedures:
  - id: minor_excision
    title: Minor skin lesion excision
    stages:
      - id: preparation
        description: surgeon positions the patient and drapes the field
        duration_s: [15.0, 30.0]
        completion:
          node: field_prepared
          description: the surgical field is draped and ready for disinfection
          entities: [surgical field]
          channels: [voice, visual]
          voice_confirm: ["field is ready", "field prepared", "ready to disinfect"]
          voice_contradict: ["field is not ready", "not draped yet"]
          visual_event: field_prepared
          voice_topics: [field, drape, draping, prepar]
          voice_subject: "field"
          voice_states: [ready, "are on", "is on"]
        needs:
          - {object: surgical_drape, mode: place, gated_by: []}
          - {object: bottle, mode: handover, gated_by: [field_prepared]}
      - id: disinfection
        description: surgeon disinfects the incision site
        duration_s: [20.0, 40.0]
        completion:
          node: disinfection_completed
          description: disinfection of the incision site is completed
          entities: [incision site, bottle]
          channels: [voice, visual]
          voice_confirm: ["disinfection completed", "disinfection is done", "done disinfecting"]
          voice_contradict: ["disinfection is not done", "still disinfecting", "not finished disinfecting"]
          visual_event: disinfection_completed
          voice_topics: [disinfect, antiseptic]
          voice_subject: "disinfection"
        needs:
          # The paper's example: one human-process node gates two deliveries.
          - {object: surgical_instrument, mode: handover, gated_by: [disinfection_completed]}
          - {object: gauze, mode: handover, gated_by: [disinfection_completed]}
      - id: excision
        description: surgeon excises the lesion
        duration_s: [25.0, 45.0]
        completion:
          node: excision_completed
          description: the lesion is excised and the wound is ready for closure
          entities: [lesion, surgical instrument]
          channels: [voice, visual]
          voice_confirm: ["excision completed", "lesion is out", "ready to close"]
          voice_contradict: ["not out yet", "still excising"]
          visual_event: excision_completed
          voice_topics: [excis, lesion, cut]
          voice_subject: "excision"
          voice_states: [out, removed]
          voice_next: [clos]
        needs:
          - {object: aluminum_box, mode: place, gated_by: []}
          - {object: syringe, mode: handover, gated_by: [excision_completed]}

  - id: wound_dressing
    title: Wound irrigation and dressing
    stages:
      - id: assessment
        description: surgeon inspects the wound
        duration_s: [15.0, 25.0]
        completion:
          node: wound_assessed
          description: the wound is assessed and irrigation can start
          entities: [wound]
          channels: [voice]
          voice_confirm: ["wound assessed", "let's irrigate", "ready to irrigate"]
          voice_contradict: ["wait, not yet", "still assessing"]
          visual_event: wound_assessed
          voice_topics: [assess, inspect, looking]
          voice_subject: "wound assessment"
        needs:
          - {object: blue_capped_cup, mode: handover, gated_by: [wound_assessed]}
          - {object: syringe, mode: handover, gated_by: [wound_assessed]}
      - id: irrigation
        description: surgeon irrigates the wound with saline
        duration_s: [20.0, 35.0]
        completion:
          node: irrigation_completed
          description: irrigation is completed and the wound can be dried
          entities: [wound, syringe, blue capped cup]
          channels: [voice, visual]
          voice_confirm: ["irrigation completed", "irrigation is done", "done irrigating"]
          voice_contradict: ["irrigation is not done", "still irrigating"]
          visual_event: irrigation_completed
          voice_topics: [irrigat, flush, rins]
          voice_subject: "irrigation"
        needs:
          - {object: gauze, mode: handover, gated_by: [irrigation_completed]}
          - {object: surgical_drape, mode: place, gated_by: []}
      - id: dressing
        description: surgeon applies the dressing
        duration_s: [20.0, 30.0]
        completion:
          node: dressing_applied
          description: the dressing is applied; used items can be collected
          entities: [dressing]
          channels: [visual]
          voice_confirm: ["dressing is on", "dressing applied"]
          voice_contradict: ["dressing is not on"]
          visual_event: dressing_applied
          voice_topics: [dress]
          voice_subject: "dressing"
          voice_states: ["on", applied, "in place"]
        needs:
          - {object: aluminum_box, mode: place, gated_by: [irrigation_completed, dressing_applied]}

  - id: laceration_repair
    title: Laceration repair under local anesthesia
    stages:
      - id: exposure
        description: surgeon exposes and inspects the laceration
        duration_s: [10.0, 20.0]
        completion:
          node: site_exposed
          description: the laceration is exposed and ready for disinfection
          entities: [laceration]
          channels: [voice, visual]
          voice_confirm: ["site is exposed", "ready for disinfection"]
          voice_contradict: ["site is not exposed"]
          visual_event: site_exposed
          voice_topics: [expos]
          voice_subject: "exposure"
          voice_states: [visible, see]
        needs:
          - {object: bottle, mode: handover, gated_by: [site_exposed]}
      - id: disinfection
        description: surgeon disinfects around the laceration
        duration_s: [15.0, 30.0]
        completion:
          node: disinfection_completed
          description: disinfection around the laceration is completed
          entities: [laceration, bottle]
          channels: [voice, visual]
          voice_confirm: ["disinfection completed", "disinfection is done", "done disinfecting"]
          voice_contradict: ["disinfection is not done", "still disinfecting"]
          visual_event: disinfection_completed
          voice_topics: [disinfect, antiseptic]
          voice_subject: "disinfection"
        needs:
          - {object: syringe, mode: handover, gated_by: [disinfection_completed]}
          - {object: gauze, mode: handover, gated_by: [disinfection_completed]}
          - {object: blue_capped_cup, mode: place, gated_by: []}
      - id: anesthesia
        description: surgeon infiltrates the local anesthetic and waits for it to act
        duration_s: [15.0, 25.0]
        completion:
          node: anesthesia_effective
          description: the local anesthetic is effective and suturing can start
          entities: [laceration, syringe]
          channels: [voice]
          voice_confirm: ["anesthesia is working", "it's numb", "ready to suture"]
          voice_contradict: ["not numb yet", "still feels it"]
          visual_event: anesthesia_effective
          voice_topics: [anesthe, anaesthe, local, numb, inject]
          voice_subject: "anesthesia"
          voice_states: [numb, working, effective, "kicked in", "taken effect", "take effect"]
          voice_inverse: [feel]
        needs:
          - {object: surgical_instrument, mode: handover, gated_by: [anesthesia_effective]}
          - {object: surgical_drape, mode: handover, gated_by: [anesthesia_effective]}
      - id: suturing
        description: surgeon sutures the laceration
        duration_s: [25.0, 40.0]
        completion:
          node: suturing_completed
          description: suturing is completed; instruments can be collected
          entities: [laceration, surgical instrument]
          channels: [voice, visual]
          voice_confirm: ["suturing completed", "last stitch", "closing done"]
          voice_contradict: ["not finished suturing", "one more stitch"]
          visual_event: suturing_completed
          voice_topics: [sutur, stitch, clos]
          voice_subject: "suturing"
          voice_states: [closed, "last stitch", "are in"]
        needs:
          - {object: aluminum_box, mode: place, gated_by: [suturing_completed]}
