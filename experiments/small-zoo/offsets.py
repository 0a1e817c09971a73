import json,struct,os,math,collections
d='datasets/zoo-small/shards/'
stats=collections.defaultdict(lambda: [0,0,0,0,0,0])
for fn in sorted(os.listdir(d))[:20]:
    f=open(d+fn,'rb'); n=struct.unpack('<Q',f.read(8))[0]; h=json.loads(f.read(n)); base=8+n
    meta=json.loads(h['__metadata__']['samples'])
    for i,m in enumerate(meta):
        if m['info']['split']!='train': continue
        def get(name):
            e=h['%04d/%s'%(i,name)]; f.seek(base+e['data_offsets'][0]); b=f.read(e['data_offsets'][1]-e['data_offsets'][0])
            return struct.unpack('<%df'%(len(b)//4),b), e['shape']
        P,ps=get('positions'); R,rs=get('rest')
        L,J=ps[0],ps[1]
        fx=m['camera']['fx']
        tot=cen=xy=z=0
        for l in range(min(L,16)):
            off=[(P[(l*J+j)*3+k]-R[j*3+k]) for j in range(J) for k in range(3)]
            c=[sum(off[j*3+k] for j in range(J))/J for k in range(3)]
            for j in range(J):
                o=off[j*3:j*3+3]
                tot+=math.sqrt(sum(x*x for x in o))
                r=[o[k]-c[k] for k in range(3)]
                cen+=math.sqrt(sum(x*x for x in r))
                xy+=math.sqrt(o[0]**2+o[1]**2)
                z+=abs(o[2])
        cnt=min(L,16)*J
        s=stats[m['info']['motion']]
        s[0]+=1; s[1]+=tot/cnt; s[2]+=cen/cnt; s[3]+=xy/cnt; s[4]+=z/cnt; s[5]+=xy/cnt*fx/2.0
for k,s in sorted(stats.items()):
    n=s[0]; print('%-12s n=%3d |off| %.3f  minus-centroid %.3f  xy %.3f  z %.3f  xy px(64) %.1f'%(k,n,s[1]/n,s[2]/n,s[3]/n,s[4]/n,s[5]/n))
