# tests for model_store
