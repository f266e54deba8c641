"""Stage-wise training of the action experts (``train.py``): the shared backbone on the whole corpus,
then each expert fine-tuned from it on cached features."""
