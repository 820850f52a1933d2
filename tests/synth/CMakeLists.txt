# tests for synth
