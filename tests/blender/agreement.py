"""The agreement figures between a Cycles render A and microsculpt's render B of one scene
(issue 23): mean ratio, the median block error after normalising by the means, and the
highlight centroids. Conventions: images are (H, W, 3) linear float arrays; luminance is
Rec. 709's; blocks are 8×8 pixels, and only blocks whose reference mean is at least 5% of
the image mean count (background blocks have B = 0, where |A − B|/B is undefined)."""

import numpy as np

BLOCK = 8
LUMA = np.array([0.2126, 0.7152, 0.0722])


def luminance(img):
    return np.asarray(img, dtype=np.float64)[..., :3] @ LUMA


def block_means(l):
    h, w = l.shape[0] // BLOCK * BLOCK, l.shape[1] // BLOCK * BLOCK
    return l[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK).mean(axis=(1, 3))


def highlight_centroid(l, fraction=0.02):
    """(x, y) centroid of the brightest `fraction` of pixels, weighted by their excess over
    the threshold (pixel centres at +0.5)."""
    t = np.quantile(l, 1 - fraction)
    w = np.clip(l - t, 0, None)
    if w.sum() <= 0:
        w = (l >= t).astype(np.float64)
    ys, xs = np.indices(l.shape)
    return float((w * (xs + 0.5)).sum() / w.sum()), float((w * (ys + 0.5)).sum() / w.sum())


def figures(a, b):
    """{'mean_ratio', 'block_median', 'centroid_a', 'centroid_b', 'centroid_distance'}."""
    la, lb = luminance(a), luminance(b)
    ma, mb = la.mean(), lb.mean()
    ba, bb = block_means(la / ma), block_means(lb / mb)
    keep = bb >= 0.05
    rel = np.abs(ba[keep] - bb[keep]) / bb[keep]
    ca, cb = highlight_centroid(la), highlight_centroid(lb)
    return {
        "mean_ratio": float(ma / mb),
        "block_median": float(np.median(rel)),
        "blocks": int(keep.sum()),
        "centroid_a": ca,
        "centroid_b": cb,
        "centroid_distance": float(np.hypot(ca[0] - cb[0], ca[1] - cb[1])),
    }
