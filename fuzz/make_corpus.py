#!/usr/bin/env python3
"""Writes the small seed corpora of the fuzz harnesses into fuzz/corpus/<harness>/.

Seeds are tiny valid inputs of each format (a few hundred bytes), written here field by field so
the corpus can be regenerated: python3 fuzz/make_corpus.py (standard library only).
"""
import gzip
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(harness, name, data):
    d = os.path.join(ROOT, harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def labels(n=4):
    return bytes((1 + (i * 7) % 3) if (i % 5) else 0 for i in range(n * n * n))


def nifti(dims, qform_code, sform_code, quatern, qoffset, srow, pixdim=(2, 2, 2), qfac=1.0,
          datatype=2, bitpix=8, data=None, n2=False):
    if n2:
        h = bytearray(540)
        struct.pack_into("<i", h, 0, 540)
        h[4:12] = b"n+2\0\r\n\x1a\n"
        struct.pack_into("<hh", h, 12, datatype, bitpix)
        struct.pack_into("<8q", h, 16, 3, *dims, 1, 1, 1, 1)
        struct.pack_into("<8d", h, 104, qfac, *pixdim, 1, 1, 1, 1)
        struct.pack_into("<q", h, 168, 544)
        struct.pack_into("<d", h, 176, 1.0)
        struct.pack_into("<ii", h, 344, qform_code, sform_code)
        struct.pack_into("<6d", h, 352, *quatern, *qoffset)
        struct.pack_into("<12d", h, 400, *srow)
        return bytes(h) + b"\0" * 4 + data
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, qfac, *pixdim, 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, 352.0)
    struct.pack_into("<f", h, 112, 1.0)
    struct.pack_into("<hh", h, 252, qform_code, sform_code)
    struct.pack_into("<6f", h, 256, *quatern, *qoffset)
    struct.pack_into("<12f", h, 280, *srow)
    h[344:348] = b"n+1\0"
    return bytes(h) + b"\0" * 4 + data


def main():
    d = labels()
    mni = (-2, 0, 0, 90, 0, 2, 0, -126, 0, 0, 2, -72)
    put("nifti", "qform_sform_disagree.nii", nifti((4, 4, 4), 1, 4, (0, 0, 0), (-20, -30, -10), mni, data=d))
    put("nifti", "rotated_qform.nii", nifti((4, 4, 4), 1, 0, (0.2, 0.1, 0.3), (5, 6, 7), mni, qfac=-1, data=d))
    put("nifti", "no_transform_int16.nii",
        nifti((3, 4, 5), 0, 0, (0, 0, 0), (0, 0, 0), mni, datatype=4, bitpix=16,
              data=b"".join(struct.pack("<h", (i % 4)) for i in range(60))))
    put("nifti", "gzipped.nii", gzip.compress(nifti((4, 4, 4), 1, 1, (0, 0, 0), (90, -126, -72),
                                                    (2, 0, 0, 90, 0, 2, 0, -126, 0, 0, 2, -72), data=d)))
    put("nifti", "nifti2.nii", nifti((4, 4, 4), 1, 2, (0, 0, 0), (1, 2, 3), mni, data=d, n2=True))

    def nrrd(extra="", encoding="raw", payload=None, sizes="4 4 4", dim=3, kinds=None, typ="uint8"):
        head = f"NRRD0004\ntype: {typ}\ndimension: {dim}\nsizes: {sizes}\nencoding: {encoding}\n"
        if typ != "uint8":
            head += "endian: little\n"
        head += "space: left-posterior-superior\n"
        if dim == 3:
            head += "space directions: (1.5,0,0) (0,1.5,0) (0,0,2.5)\n"
        else:
            head += "space directions: none (1,0,0) (0,1,0) (0,0,1)\n"
        if kinds:
            head += f"kinds: {kinds}\n"
        head += "space origin: (10,-20,30)\n" + extra + "\n"
        return head.encode() + payload

    put("nrrd", "raw.nrrd", nrrd(payload=d))
    put("nrrd", "gzip.nrrd", nrrd(encoding="gzip", payload=gzip.compress(d)))
    put("nrrd", "uint16.nrrd", nrrd(typ="uint16", payload=b"".join(struct.pack("<H", x) for x in d)))
    seg = ("Segment0_ID:=liver\nSegment0_Name:=liver\nSegment0_Color:=0.8 0.2 0.2\n"
           "Segment0_LabelValue:=1\nSegment0_Layer:=0\nSegment1_ID:=vessel\nSegment1_Name:=vessel\n"
           "Segment1_Color:=0.1 0.1 0.9\nSegment1_LabelValue:=2\nSegment1_Layer:=0\n")
    put("seg_nrrd", "one_layer.seg.nrrd", nrrd(extra=seg, encoding="gzip", payload=gzip.compress(d)))
    two = bytes(x % 2 for x in d) + bytes((x // 2) for x in d)
    seg2 = seg.replace("Segment1_LabelValue:=2", "Segment1_LabelValue:=1").replace(
        "Segment1_Layer:=0", "Segment1_Layer:=1")
    put("seg_nrrd", "two_layers.seg.nrrd",
        nrrd(extra=seg2, payload=two, sizes="2 4 4 4", dim=4, kinds="list domain domain domain"))
    put("seg_nrrd", "old_slicer.seg.nrrd", nrrd(extra="Segment0_ID:=a\nSegment0_Name:=a\n", payload=d))

    def mha(compressed, cds=None, typ="MET_UCHAR", payload=d, msb=False):
        head = ("ObjectType = Image\nNDims = 3\nBinaryData = True\n"
                f"BinaryDataByteOrderMSB = {'True' if msb else 'False'}\n"
                f"CompressedData = {'True' if compressed else 'False'}\n")
        body = zlib.compress(payload) if compressed else payload
        if compressed:
            head += f"CompressedDataSize = {len(body) if cds is None else cds}\n"
        head += ("TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 1 2 3\nElementSpacing = 0.5 0.5 1.2\n"
                 f"DimSize = 4 4 4\nElementType = {typ}\nElementDataFile = LOCAL\n")
        return head.encode() + body

    put("metaimage", "raw.mha", mha(False))
    put("metaimage", "zlib.mha", mha(True))
    put("metaimage", "undercount.mha", mha(True, cds=5))
    put("metaimage", "msb_short.mha", mha(True, cds=4, typ="MET_SHORT", msb=True,
                                          payload=b"".join(struct.pack(">h", x) for x in d)))

    put("label_table", "itksnap.txt",
        '# ITK-SNAP Label Description File\n    0     0    0    0        0  0  0    "Clear Label"\n'
        '    1   255    0    0        1  1  1    "Liver"\n    2     0  255    0      0.5  1  1    "Vessel"\n')
    put("label_table", "slicer.ctbl", "# Color table\n0 Background 0 0 0 0\n1 liver 200 80 80 255\n2 portal vein 0 0 255 255\n")
    put("label_table", "slicer.csv",
        "LabelValue,Name,Color_R,Color_G,Color_B,Color_A\n1,liver,200,80,80,255\n2,vessel,0,0,255,255\n")
    put("label_table", "freesurfer.txt", "0   Unknown   0   0   0   0\n2   Left-Cerebral-White-Matter   245 245 245 0\n")

    here = os.path.dirname(os.path.abspath(__file__))
    for preset in sorted(os.listdir(os.path.join(here, "..", "pipelines", "presets"))):
        with open(os.path.join(here, "..", "pipelines", "presets", preset), "rb") as f:
            put("config", preset, f.read())
    put("config", "options.json", '{"target-ratio": 0.05, "merge": ["3:2", "5:4"], "no-tets": true, "smooth": "taubin"}\n')
    put("config", "arrays.toml", 'formats = "vtp,stl"\nmerge = ["1:2"]\nthreads = 2\nquality = false\n')


if __name__ == "__main__":
    main()
