"""Browser preview of stand-up routines with meshcat (depends on standup; standup never imports viz)."""
