"""The adaptive loading schedule, measured on the UCS test."""
