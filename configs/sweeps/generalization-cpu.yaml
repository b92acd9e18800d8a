# Issue 21's study: does a pretrained encoder (occupancy, as Michelangelo's
# ShapeVAE; frozen as MeshAnything V2 trains, or fine-tuned) let the tiny
# model answer shapes it never saw better than an encoder trained from
# scratch with the decoder, and better than looking up the nearest training
# mesh (the retrieval row)? Held-out shapes are held out of the encoder's
# pretraining too (make generalization-data takes them from its eval split).
# Each training is 12000 steps (0.8 s/step here: about 2.7 hours on 2 cores,
# under the issue's 3); a rerun resumes.
#   make generalization-data
#   build/meshlm sweep --config configs/sweeps/generalization-cpu.yaml
sweep:
  base: ../train/generalization-cpu.yaml
  out: sweeps-out/generalization-cpu
  eval: {limit: 64, samples: 10000, seed: 0, greedy: true, retrieval: train}
  variants:
    - {name: frozen-unseen, train: [model.encoder.init=generalization-data/encoder, model.encoder.trainable=false]}
    - {name: frozen-seen, train: [model.encoder.init=generalization-data/encoder, model.encoder.trainable=false],
       eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: scratch-unseen, train: [model.encoder.trainable=true]}
    - {name: scratch-seen, train: [model.encoder.trainable=true], eval: {data: generalization-data/meshes/train.h5, limit: 32}}
    - {name: finetuned-unseen, train: [model.encoder.init=generalization-data/encoder, model.encoder.trainable=true]}
    - {name: finetuned-seen, train: [model.encoder.init=generalization-data/encoder, model.encoder.trainable=true],
       eval: {data: generalization-data/meshes/train.h5, limit: 32}}
