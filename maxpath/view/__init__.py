"""``maxpath view``: one self-contained HTML page that plays a bake in any current browser, offline.

The page embeds the .glb ``maxpath bake`` writes (built in memory) and plays it through three.js's
own ``GLTFLoader`` and ``AnimationMixer``; three.js comes from npm, pinned in ``viewer/package.json``
and bundled with the page's script (``viewer/src/view.js``) into ``maxpath/view/assets`` when
maxpath is built (``setup.py``). :mod:`maxpath.view.page` makes the page; docs/view.md says what
it shows and how a pipeline reads its ``#check`` output.
"""
