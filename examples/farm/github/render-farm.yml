# A render farm on GitHub Actions: copy to .github/workflows/ of a repository holding the scene.
# One job builds nimbus; a matrix of jobs renders the shards of the animation in parallel, each
# uploading its frames; a final job downloads them all and assembles the GIF. A second matrix
# renders one large frame as histogram parts, merged by its final job.
name: render-farm
on: workflow_dispatch

env:
  SCENE: scenes/stratus.ron

jobs:
  build:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - run: cargo build --release --locked
      - uses: actions/upload-artifact@v4
        with: { name: nimbus, path: target/release/nimbus }

  frames:
    needs: build
    runs-on: ubuntu-latest
    strategy:
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with: { name: nimbus, path: bin }
      - run: chmod +x bin/nimbus
      - run: bin/nimbus render "$SCENE" -o frames --shard ${{ matrix.shard }}/4
      # The frames and this shard's manifest (assemble reads the frame rate and range from it).
      - uses: actions/upload-artifact@v4
        with: { name: "frames-${{ matrix.shard }}", path: frames/ }

  assemble:
    needs: frames
    runs-on: ubuntu-latest
    steps:
      - uses: actions/download-artifact@v4
        with: { name: nimbus, path: bin }
      - uses: actions/download-artifact@v4
        with: { pattern: "frames-*", path: frames, merge-multiple: true }
      - run: chmod +x bin/nimbus && bin/nimbus assemble frames -o stratus.gif
      - uses: actions/upload-artifact@v4
        with: { name: gif, path: stratus.gif }

  poster-parts:
    needs: build
    runs-on: ubuntu-latest
    strategy:
      matrix:
        part: [1, 2, 3, 4, 5, 6, 7, 8]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with: { name: nimbus, path: bin }
      - run: chmod +x bin/nimbus
      - run: >-
          bin/nimbus render "$SCENE" --frame 48 --size 8192x2048 --iterations 2e10
          --points-shard ${{ matrix.part }}/8 -o parts
      - uses: actions/upload-artifact@v4
        with: { name: "part-${{ matrix.part }}", path: parts/ }

  poster:
    needs: poster-parts
    runs-on: ubuntu-latest
    steps:
      - uses: actions/download-artifact@v4
        with: { name: nimbus, path: bin }
      - uses: actions/download-artifact@v4
        with: { pattern: "part-*", path: parts, merge-multiple: true }
      # The parts carry the scene: the merge needs no checkout.
      - run: chmod +x bin/nimbus && bin/nimbus merge parts -o stratus-poster.png
      - uses: actions/upload-artifact@v4
        with: { name: poster, path: stratus-poster.png }
