"""The RoboAssist action expert: a shared visuomotor backbone and one action-chunk head per expert."""
