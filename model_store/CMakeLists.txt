# model_store
